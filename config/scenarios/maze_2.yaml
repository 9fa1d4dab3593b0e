# maze_2: one of the paper's 20 environments (category maze).
# Paper Table 1 optimal length 45.67; ours (seed 0 / mean of seeds 0..99): 45.70 / 45.71 m.
# Format: docs/scenarios.md and config/scenarios/example_annotated.yaml.
name: maze_2
category: maze
description: >-
  A large perfect maze of 2.5 m cells (6 x 6) whose solution winds through most of it (the
  longest environment of the set); movers bounce and wander in the corridors.
bounds: [0, 0, 15, 15]
start: {x: 1.25, y: 1.25, theta_deg: 0}
goal: {x: 13.75, y: 13.75, tolerance: 0.3}
time_limit: 205  # [s] about 4 x optimal / (1 m/s) + 20 s
static_obstacles:
  - {type: wall, from: [2.5, 2.4], to: [2.5, 5.1], thickness: 0.2, fixed: true}
  - {type: wall, from: [2.5, 7.4], to: [2.5, 12.6], thickness: 0.2, fixed: true}
  - {type: wall, from: [5, 0], to: [5, 2.6], thickness: 0.2, fixed: true}
  - {type: wall, from: [5, 7.4], to: [5, 10.1], thickness: 0.2, fixed: true}
  - {type: wall, from: [7.5, 2.4], to: [7.5, 7.6], thickness: 0.2, fixed: true}
  - {type: wall, from: [10, 0], to: [10, 2.6], thickness: 0.2, fixed: true}
  - {type: wall, from: [10, 4.9], to: [10, 10.1], thickness: 0.2, fixed: true}
  - {type: wall, from: [12.5, 7.4], to: [12.5, 12.6], thickness: 0.2, fixed: true}
  - {type: wall, from: [0, 2.5], to: [2.6, 2.5], thickness: 0.2, fixed: true}
  - {type: wall, from: [9.9, 2.5], to: [12.6, 2.5], thickness: 0.2, fixed: true}
  - {type: wall, from: [2.4, 5], to: [12.6, 5], thickness: 0.2, fixed: true}
  - {type: wall, from: [12.4, 7.5], to: [15, 7.5], thickness: 0.2, fixed: true}
  - {type: wall, from: [4.9, 10], to: [10.1, 10], thickness: 0.2, fixed: true}
  - {type: wall, from: [2.4, 12.5], to: [12.6, 12.5], thickness: 0.2, fixed: true}
dynamic_obstacles:
  - name: ball_1
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [6.25, 6.25]
    motion: {kind: bounce}
  - name: ball_2
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [11.25, 3.75]
    motion: {kind: bounce}
  - name: ball_3
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [3.75, 11.25]
    motion: {kind: bounce}
  - name: ball_4
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [8.75, 11.25]
    motion: {kind: bounce}
  - name: walker_1
    shape: {type: ngon, radius: 0.25, sides: 5}
    position: [13.75, 6.25]
    motion: {kind: random_walk}
  - name: walker_2
    shape: {type: rectangle, width: 0.3, height: 0.3}
    position: [6.25, 13.75]
    motion: {kind: random_walk}
randomisation:
  static: {xy: 0, angle_deg: 0}
  dynamic: {xy: 0.5, speed: [0.2, 0.8], heading_deg: [0, 360]}
  extra_static:
    count: [2, 5]
    gap: 0.8
    shapes:
      - {type: circle, radius: [0.15, 0.3], segments: 12}
      - {type: rectangle, width: [0.3, 0.5], height: [0.3, 0.5]}
      - {type: ngon, radius: [0.2, 0.35], sides: [3, 6]}
