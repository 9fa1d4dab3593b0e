# mix_1: one of the paper's 20 environments (category mix).
# Paper Table 1 optimal length 9.59; ours (seed 0 / mean of seeds 0..99): 9.61 / 9.61 m.
# Format: docs/scenarios.md and config/scenarios/example_annotated.yaml.
name: mix_1
category: mix
description: >-
  A short run through a little of everything: a U-trap facing the start, a 0.7 m gap between two
  blocks, an L, a bowl and convex shapes, with bouncing, patrolling and random-walking obstacles.
bounds: [0, 0, 12, 12]
start: {x: 1.5, y: 1.5, theta_deg: 45}
goal: {x: 8.05, y: 8.05, tolerance: 0.3}
time_limit: 60  # [s] about 4 x optimal / (1 m/s) + 20 s
static_obstacles:
  - {type: u_trap, center: [3.9, 3.9], width: 1.8, depth: 1.2, thickness: 0.2, angle_deg: 225}
  - {type: rectangle, center: [5.1, 6.9], width: 1.6, height: 0.8, angle_deg: -45, fixed: true}
  - {type: rectangle, center: [6.9, 5.1], width: 1.6, height: 0.8, angle_deg: -45, fixed: true}
  - {type: l_shape, corner: [8.5, 4], length_a: 1.4, length_b: 1.2, thickness: 0.25, angle_deg: 90}
  - {type: bowl, center: [3.5, 9], radius: 0.7, thickness: 0.2, span_deg: 180, angle_deg: -45}
  - {type: circle, center: [9.5, 9.8], radius: 0.4}
  - {type: ngon, center: [9.8, 6.8], radius: 0.45, sides: 3}
dynamic_obstacles:
  - name: ball_1
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [8, 1.5]
    motion: {kind: bounce}
  - name: guard
    shape: {type: rectangle, width: 0.3, height: 0.3}
    motion: {kind: patrol, waypoints: [[1.5, 10.5], [6, 10.5]], loop: false}
  - name: walker
    shape: {type: ngon, radius: 0.25, sides: 5}
    position: [10.5, 2.5]
    motion: {kind: random_walk}
randomisation:
  static: {xy: 0.3, angle_deg: 10}
  dynamic: {xy: 0.8, speed: [0.2, 0.8], heading_deg: [0, 360]}
