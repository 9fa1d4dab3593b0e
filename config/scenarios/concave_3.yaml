# concave_3: one of the paper's 20 environments (category concave).
# Paper Table 1 optimal length 11.44; ours (seed 0 / mean of seeds 0..99): 11.47 / 11.46 m.
# Format: docs/scenarios.md and config/scenarios/example_annotated.yaml.
name: concave_3
category: concave
description: >-
  A scatter of L-shapes, small U-traps and bowls of random orientation jitter between start (top
  left) and goal; a keyframed obstacle loops through the middle.
bounds: [0, 0, 15, 15]
start: {x: 1.5, y: 13.5, theta_deg: -45}
goal: {x: 9.2, y: 6, tolerance: 0.3}
time_limit: 70  # [s] about 4 x optimal / (1 m/s) + 20 s
static_obstacles:
  - {type: l_shape, corner: [4.2, 10.2], length_a: 1.8, length_b: 1.6, thickness: 0.25, angle_deg: 0}
  - {type: u_trap, center: [6.3, 8.6], width: 1.8, depth: 1.3, thickness: 0.2, angle_deg: 135}
  - {type: bowl, center: [8, 7], radius: 0.8, thickness: 0.22, span_deg: 180, angle_deg: 135}
  - {type: l_shape, corner: [9.5, 9.5], length_a: 1.5, length_b: 2, thickness: 0.25, angle_deg: 180}
  - {type: u_trap, center: [3.5, 6.5], width: 1.5, depth: 1.5, thickness: 0.2, angle_deg: 45}
  - {type: l_shape, corner: [11.5, 4], length_a: 1.5, length_b: 1.5, thickness: 0.25, angle_deg: 90}
dynamic_obstacles:
  - name: orbiter
    shape: {type: circle, radius: 0.3, segments: 12}
    motion: {kind: keyframes, period: 14, keyframes: [[0, 11, 13.5], [5, 14, 12], [10, 13.5, 9]]}
  - name: ball_1
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [2.5, 2.5]
    motion: {kind: bounce}
  - name: ball_2
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [13, 13]
    motion: {kind: bounce}
  - name: walker
    shape: {type: ngon, radius: 0.3, sides: 3}
    position: [12.5, 2]
    motion: {kind: random_walk}
randomisation:
  static: {xy: 0.3, angle_deg: 15}
  dynamic: {xy: 0.8, speed: [0.2, 1], heading_deg: [0, 360]}
