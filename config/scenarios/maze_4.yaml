# maze_4: one of the paper's 20 environments (category maze).
# Paper Table 1 optimal length 8.88; ours (seed 0 / mean of seeds 0..99): 8.88 / 8.88 m.
# Format: docs/scenarios.md and config/scenarios/example_annotated.yaml.
name: maze_4
category: maze
description: >-
  A small, tight perfect maze of 1.6 m cells (5 x 5) in an 8 m square; corridors 1.4 m wide, with
  bouncing and wandering obstacles.
bounds: [0, 0, 8, 8]
start: {x: 0.8, y: 0.8, theta_deg: 0}
goal: {x: 5.6, y: 4, tolerance: 0.3}
time_limit: 60  # [s] about 4 x optimal / (1 m/s) + 20 s
static_obstacles:
  - {type: wall, from: [1.6, 0], to: [1.6, 4.9], thickness: 0.2, fixed: true}
  - {type: wall, from: [3.2, 3.1], to: [3.2, 4.9], thickness: 0.2, fixed: true}
  - {type: wall, from: [4.8, 1.5], to: [4.8, 3.3], thickness: 0.2, fixed: true}
  - {type: wall, from: [4.8, 4.7], to: [4.8, 6.5], thickness: 0.2, fixed: true}
  - {type: wall, from: [6.4, 3.1], to: [6.4, 6.5], thickness: 0.2, fixed: true}
  - {type: wall, from: [3.1, 1.6], to: [4.9, 1.6], thickness: 0.2, fixed: true}
  - {type: wall, from: [6.3, 1.6], to: [8, 1.6], thickness: 0.2, fixed: true}
  - {type: wall, from: [3.1, 3.2], to: [6.5, 3.2], thickness: 0.2, fixed: true}
  - {type: wall, from: [1.5, 4.8], to: [3.3, 4.8], thickness: 0.2, fixed: true}
  - {type: wall, from: [0, 6.4], to: [4.9, 6.4], thickness: 0.2, fixed: true}
dynamic_obstacles:
  - name: ball_1
    shape: {type: circle, radius: 0.2, segments: 12}
    position: [2.4, 4]
    motion: {kind: bounce}
  - name: ball_2
    shape: {type: circle, radius: 0.2, segments: 12}
    position: [7.2, 2.4]
    motion: {kind: bounce}
  - name: walker
    shape: {type: rectangle, width: 0.3, height: 0.25}
    position: [2.4, 7.2]
    motion: {kind: random_walk}
randomisation:
  static: {xy: 0, angle_deg: 0}
  dynamic: {xy: 0.3, speed: [0.2, 0.6], heading_deg: [0, 360]}
