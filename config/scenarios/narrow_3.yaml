# narrow_3: one of the paper's 20 environments (category narrow).
# Paper Table 1 optimal length 8.75; ours (seed 0 / mean of seeds 0..99): 8.82 / 8.76 m.
# Format: docs/scenarios.md and config/scenarios/example_annotated.yaml.
name: narrow_3
category: narrow
description: >-
  Two rooms separated by one wall with a single 0.65 m door between the start and the goal; a
  pillar narrows the approach and obstacles move on both sides.
bounds: [0, 0, 12, 12]
start: {x: 3, y: 2.5, theta_deg: 90}
goal: {x: 8.3, y: 9.3, tolerance: 0.3}
time_limit: 60  # [s] about 4 x optimal / (1 m/s) + 20 s
static_obstacles:
  - {type: wall, from: [0, 6], to: [5.675, 6], thickness: 0.3, fixed: true}
  - {type: wall, from: [6.325, 6], to: [12, 6], thickness: 0.3, fixed: true}
  - {type: circle, center: [4.6, 4.2], radius: 0.35}
  - {type: rectangle, center: [9.5, 3.5], width: 1, height: 1, angle_deg: 30}
  - {type: ngon, center: [3, 9.5], radius: 0.6, sides: 6}
dynamic_obstacles:
  - name: ball_1
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [9, 1.5]
    motion: {kind: bounce}
  - name: ball_2
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [2, 8]
    motion: {kind: bounce}
  - name: walker
    shape: {type: rectangle, width: 0.3, height: 0.3}
    position: [10.5, 10.5]
    motion: {kind: random_walk}
randomisation:
  static: {xy: 0.3, angle_deg: 15}
  dynamic: {xy: 0.8, speed: [0.2, 0.8], heading_deg: [0, 360]}
