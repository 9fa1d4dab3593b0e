# narrow_4: one of the paper's 20 environments (category narrow).
# Paper Table 1 optimal length 9.65; ours (seed 0 / mean of seeds 0..99): 9.65 / 9.65 m.
# Format: docs/scenarios.md and config/scenarios/example_annotated.yaml.
name: narrow_4
category: narrow
description: >-
  A slalom: three full-height walls, each with one 0.7 m passage, alternately high and low;
  obstacles bounce in the lanes between them.
bounds: [0, 0, 12, 15]
start: {x: 1.5, y: 7.5, theta_deg: 0}
goal: {x: 10.5, y: 7.5, tolerance: 0.3}
time_limit: 60  # [s] about 4 x optimal / (1 m/s) + 20 s
static_obstacles:
  - {type: wall, from: [4, 0], to: [4, 7.75], thickness: 0.25, fixed: true}
  - {type: wall, from: [4, 8.45], to: [4, 15], thickness: 0.25, fixed: true}
  - {type: wall, from: [6, 0], to: [6, 6.55], thickness: 0.25, fixed: true}
  - {type: wall, from: [6, 7.25], to: [6, 15], thickness: 0.25, fixed: true}
  - {type: wall, from: [8, 0], to: [8, 7.75], thickness: 0.25, fixed: true}
  - {type: wall, from: [8, 8.45], to: [8, 15], thickness: 0.25, fixed: true}
  - {type: circle, center: [2.5, 11], radius: 0.5}
  - {type: rectangle, center: [10, 3.5], width: 0.8, height: 1.2}
dynamic_obstacles:
  - name: lane_1
    shape: {type: circle, radius: 0.2, segments: 12}
    position: [5, 12]
    motion: {kind: bounce}
  - name: lane_2
    shape: {type: circle, radius: 0.2, segments: 12}
    position: [7, 3]
    motion: {kind: bounce}
  - name: ball_1
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [2, 2.5]
    motion: {kind: bounce}
  - name: walker
    shape: {type: ngon, radius: 0.25, sides: 5}
    position: [10.5, 12]
    motion: {kind: random_walk}
randomisation:
  static: {xy: 0.3, angle_deg: 15}
  dynamic: {xy: 0.8, speed: [0.2, 0.8], heading_deg: [0, 360]}
