# maze_3: one of the paper's 20 environments (category maze).
# Paper Table 1 optimal length 12.33; ours (seed 0 / mean of seeds 0..99): 12.37 / 12.37 m.
# Format: docs/scenarios.md and config/scenarios/example_annotated.yaml.
name: maze_3
category: maze
description: >-
  A perfect maze of 2 m cells (5 x 5) in a 10 m square, corridors 1.8 m wide; random pillars and
  bouncing obstacles.
bounds: [0, 0, 10, 10]
start: {x: 1, y: 1, theta_deg: 0}
goal: {x: 7, y: 7, tolerance: 0.3}
time_limit: 70  # [s] about 4 x optimal / (1 m/s) + 20 s
static_obstacles:
  - {type: wall, from: [2, 0], to: [2, 2.1], thickness: 0.2, fixed: true}
  - {type: wall, from: [2, 7.9], to: [2, 10], thickness: 0.2, fixed: true}
  - {type: wall, from: [4, 1.9], to: [4, 8.1], thickness: 0.2, fixed: true}
  - {type: wall, from: [6, 3.9], to: [6, 6.1], thickness: 0.2, fixed: true}
  - {type: wall, from: [8, 0], to: [8, 4.1], thickness: 0.2, fixed: true}
  - {type: wall, from: [8, 5.9], to: [8, 8.1], thickness: 0.2, fixed: true}
  - {type: wall, from: [3.9, 2], to: [6.1, 2], thickness: 0.2, fixed: true}
  - {type: wall, from: [0, 4], to: [4.1, 4], thickness: 0.2, fixed: true}
  - {type: wall, from: [5.9, 4], to: [8.1, 4], thickness: 0.2, fixed: true}
  - {type: wall, from: [1.9, 6], to: [4.1, 6], thickness: 0.2, fixed: true}
  - {type: wall, from: [3.9, 8], to: [8.1, 8], thickness: 0.2, fixed: true}
dynamic_obstacles:
  - name: ball_1
    shape: {type: circle, radius: 0.2, segments: 12}
    position: [5, 5]
    motion: {kind: bounce}
  - name: ball_2
    shape: {type: circle, radius: 0.2, segments: 12}
    position: [9, 3]
    motion: {kind: bounce}
  - name: ball_3
    shape: {type: circle, radius: 0.2, segments: 12}
    position: [3, 9]
    motion: {kind: bounce}
  - name: walker
    shape: {type: rectangle, width: 0.3, height: 0.3}
    position: [7, 1]
    motion: {kind: random_walk}
randomisation:
  static: {xy: 0, angle_deg: 0}
  dynamic: {xy: 0.4, speed: [0.2, 0.7], heading_deg: [0, 360]}
  extra_static:
    count: [1, 3]
    gap: 0.8
    shapes:
      - {type: circle, radius: [0.15, 0.25], segments: 12}
