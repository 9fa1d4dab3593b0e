# convex_3: one of the paper's 20 environments (category convex).
# Paper Table 1 optimal length 13.16; ours (seed 0 / mean of seeds 0..99): 13.24 / 13.18 m.
# Format: docs/scenarios.md and config/scenarios/example_annotated.yaml.
name: convex_3
category: convex
description: >-
  A lattice of pillars (circles, squares, hexagons, 2 m apart) jittered per run; the robot
  threads the diagonal between them while eight obstacles bounce and wander through the lattice.
bounds: [0, 0, 13, 13]
start: {x: 1.2, y: 1.2, theta_deg: 45}
goal: {x: 9.6, y: 11.2, tolerance: 0.3}
time_limit: 75  # [s] about 4 x optimal / (1 m/s) + 20 s
static_obstacles:
  - {type: circle, center: [2.6, 2.6], radius: 0.35}
  - {type: rectangle, center: [2.6, 4.6], width: 0.6, height: 0.6, angle_deg: 45}
  - {type: ngon, center: [2.6, 6.6], radius: 0.38, sides: 6}
  - {type: circle, center: [2.6, 8.6], radius: 0.35}
  - {type: rectangle, center: [2.6, 10.6], width: 0.6, height: 0.6, angle_deg: 45}
  - {type: ngon, center: [4.6, 2.6], radius: 0.38, sides: 6}
  - {type: circle, center: [4.6, 4.6], radius: 0.35}
  - {type: rectangle, center: [4.6, 6.6], width: 0.6, height: 0.6, angle_deg: 45}
  - {type: ngon, center: [4.6, 8.6], radius: 0.38, sides: 6}
  - {type: circle, center: [4.6, 10.6], radius: 0.35}
  - {type: rectangle, center: [6.6, 2.6], width: 0.6, height: 0.6, angle_deg: 45}
  - {type: ngon, center: [6.6, 4.6], radius: 0.38, sides: 6}
  - {type: circle, center: [6.6, 6.6], radius: 0.35}
  - {type: rectangle, center: [6.6, 8.6], width: 0.6, height: 0.6, angle_deg: 45}
  - {type: ngon, center: [6.6, 10.6], radius: 0.38, sides: 6}
  - {type: circle, center: [8.6, 2.6], radius: 0.35}
  - {type: rectangle, center: [8.6, 4.6], width: 0.6, height: 0.6, angle_deg: 45}
  - {type: ngon, center: [8.6, 6.6], radius: 0.38, sides: 6}
  - {type: circle, center: [8.6, 8.6], radius: 0.35}
  - {type: rectangle, center: [8.6, 10.6], width: 0.6, height: 0.6, angle_deg: 45}
  - {type: ngon, center: [10.6, 2.6], radius: 0.38, sides: 6}
  - {type: circle, center: [10.6, 4.6], radius: 0.35}
  - {type: rectangle, center: [10.6, 6.6], width: 0.6, height: 0.6, angle_deg: 45}
  - {type: ngon, center: [10.6, 8.6], radius: 0.38, sides: 6}
  - {type: circle, center: [10.6, 10.6], radius: 0.35}
dynamic_obstacles:
  - name: ball_1
    shape: {type: circle, radius: 0.2, segments: 12}
    position: [3.6, 7.6]
    motion: {kind: bounce}
  - name: ball_2
    shape: {type: circle, radius: 0.2, segments: 12}
    position: [7.6, 3.6]
    motion: {kind: bounce}
  - name: ball_3
    shape: {type: circle, radius: 0.2, segments: 12}
    position: [5.6, 11.6]
    motion: {kind: bounce}
  - name: ball_4
    shape: {type: circle, radius: 0.2, segments: 12}
    position: [11.6, 5.6]
    motion: {kind: bounce}
  - name: walker_1
    shape: {type: rectangle, width: 0.3, height: 0.3}
    position: [5.6, 5.6]
    motion: {kind: random_walk, turn_rate: 1}
  - name: walker_2
    shape: {type: rectangle, width: 0.3, height: 0.3}
    position: [3.6, 11.6]
    motion: {kind: random_walk, turn_rate: 1}
  - name: walker_3
    shape: {type: rectangle, width: 0.3, height: 0.3}
    position: [11.6, 1.6]
    motion: {kind: random_walk, turn_rate: 1}
  - name: walker_4
    shape: {type: rectangle, width: 0.3, height: 0.3}
    position: [7.6, 7.6]
    motion: {kind: random_walk, turn_rate: 1}
randomisation:
  static: {xy: 0.25, angle_deg: 30}
  dynamic: {xy: 0.5, speed: [0.2, 0.8], heading_deg: [0, 360]}
