# convex_2: one of the paper's 20 environments (category convex).
# Paper Table 1 optimal length 12.15; ours (seed 0 / mean of seeds 0..99): 12.31 / 12.15 m.
# Format: docs/scenarios.md and config/scenarios/example_annotated.yaml.
name: convex_2
category: convex
description: >-
  A left-to-right crossing of a field of convex obstacles: three fixed ones near the straight
  line and 4-7 small ones placed at random per run; bouncing, random-walking and one keyframed
  obstacle.
bounds: [0, 0, 15, 15]
start: {x: 1.5, y: 7.5, theta_deg: 0}
goal: {x: 13.5, y: 7.5, tolerance: 0.3}
time_limit: 70  # [s] about 4 x optimal / (1 m/s) + 20 s
static_obstacles:
  - {type: circle, center: [4.3, 8], radius: 0.5}
  - {type: ngon, center: [7.2, 6.9], radius: 0.7, sides: 6}
  - {type: rectangle, center: [10.2, 8], width: 1, height: 0.6, angle_deg: 15}
  - {type: ngon, center: [6, 11], radius: 0.8, sides: 4, angle_deg: 10}
  - {type: circle, center: [9.5, 3.5], radius: 0.7}
dynamic_obstacles:
  - name: ball_1
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [5, 3]
    motion: {kind: bounce}
  - name: ball_2
    shape: {type: circle, radius: 0.2, segments: 12}
    position: [9, 12]
    motion: {kind: bounce}
  - name: ball_3
    shape: {type: circle, radius: 0.3, segments: 12}
    position: [12, 3]
    motion: {kind: bounce}
  - name: walker_1
    shape: {type: ngon, radius: 0.25, sides: 5}
    position: [3.5, 12]
    motion: {kind: random_walk}
  - name: walker_2
    shape: {type: rectangle, width: 0.4, height: 0.3}
    position: [12, 11.5]
    motion: {kind: random_walk}
  - name: orbiter
    shape: {type: circle, radius: 0.3, segments: 12}
    motion: {kind: keyframes, period: 12, keyframes: [[0, 9, 13.2], [4, 12.5, 12.2], [8, 11, 10.4]]}
randomisation:
  static: {xy: 0.4, angle_deg: 20}
  dynamic: {xy: 0.8, speed: [0.3, 1.2], heading_deg: [0, 360]}
  extra_static:
    count: [4, 7]
    region: [3, 2, 12, 13]
    gap: 0.5
    shapes:
      - {type: circle, radius: [0.15, 0.3], segments: 12}
      - {type: rectangle, width: [0.3, 0.5], height: [0.3, 0.5]}
      - {type: ngon, radius: [0.2, 0.35], sides: [3, 6]}
