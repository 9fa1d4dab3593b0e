# maze_1: one of the paper's 20 environments (category maze).
# Paper Table 1 optimal length 15.89; ours (seed 0 / mean of seeds 0..99): 15.90 / 15.90 m.
# Format: docs/scenarios.md and config/scenarios/example_annotated.yaml.
name: maze_1
category: maze
description: >-
  A perfect maze of 3 m cells (5 x 5) with wide corridors; pillars appear at random in the
  corridors and obstacles bounce along them.
bounds: [0, 0, 15, 15]
start: {x: 1.5, y: 1.5, theta_deg: 0}
goal: {x: 10.5, y: 10.5, tolerance: 0.3}
time_limit: 85  # [s] about 4 x optimal / (1 m/s) + 20 s
static_obstacles:
  - {type: wall, from: [3, 0], to: [3, 3.1], thickness: 0.2, fixed: true}
  - {type: wall, from: [3, 8.9], to: [3, 12.1], thickness: 0.2, fixed: true}
  - {type: wall, from: [6, 5.9], to: [6, 9.1], thickness: 0.2, fixed: true}
  - {type: wall, from: [6, 11.9], to: [6, 15], thickness: 0.2, fixed: true}
  - {type: wall, from: [9, 2.9], to: [9, 6.1], thickness: 0.2, fixed: true}
  - {type: wall, from: [9, 8.9], to: [9, 12.1], thickness: 0.2, fixed: true}
  - {type: wall, from: [2.9, 3], to: [9.1, 3], thickness: 0.2, fixed: true}
  - {type: wall, from: [11.9, 3], to: [15, 3], thickness: 0.2, fixed: true}
  - {type: wall, from: [0, 6], to: [6.1, 6], thickness: 0.2, fixed: true}
  - {type: wall, from: [8.9, 6], to: [12.1, 6], thickness: 0.2, fixed: true}
  - {type: wall, from: [5.9, 9], to: [12.1, 9], thickness: 0.2, fixed: true}
  - {type: wall, from: [2.9, 12], to: [6.1, 12], thickness: 0.2, fixed: true}
  - {type: wall, from: [11.9, 12], to: [15, 12], thickness: 0.2, fixed: true}
dynamic_obstacles:
  - name: ball_1
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [7.5, 4.5]
    motion: {kind: bounce}
  - name: ball_2
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [13.5, 7.5]
    motion: {kind: bounce}
  - name: ball_3
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [4.5, 13.5]
    motion: {kind: bounce}
  - name: ball_4
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [10.5, 13.5]
    motion: {kind: bounce}
  - name: walker
    shape: {type: rectangle, width: 0.35, height: 0.35}
    position: [13.5, 1.5]
    motion: {kind: random_walk}
randomisation:
  static: {xy: 0, angle_deg: 0}
  dynamic: {xy: 0.6, speed: [0.2, 0.8], heading_deg: [0, 360]}
  extra_static:
    count: [2, 4]
    gap: 0.9
    shapes:
      - {type: circle, radius: [0.15, 0.3], segments: 12}
      - {type: rectangle, width: [0.3, 0.5], height: [0.3, 0.5]}
      - {type: ngon, radius: [0.2, 0.35], sides: [3, 6]}
