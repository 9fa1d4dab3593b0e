# mix_3: one of the paper's 20 environments (category mix).
# Paper Table 1 optimal length 12.40; ours (seed 0 / mean of seeds 0..99): 12.29 / 12.39 m.
# Format: docs/scenarios.md and config/scenarios/example_annotated.yaml.
name: mix_3
category: mix
description: >-
  Bottom left to top: a wall with a 0.8 m door, a U-trap behind it, L-shapes, a bowl and 3-6
  random convex obstacles per run; eight movers.
bounds: [0, 0, 15, 15]
start: {x: 1.5, y: 1.5, theta_deg: 60}
goal: {x: 9.35, y: 10.75, tolerance: 0.3}
time_limit: 70  # [s] about 4 x optimal / (1 m/s) + 20 s
static_obstacles:
  - {type: wall, from: [0, 5.5], to: [4.1, 5.5], thickness: 0.3, fixed: true}
  - {type: wall, from: [4.9, 5.5], to: [11, 5.5], thickness: 0.3, fixed: true}
  - {type: u_trap, center: [5, 8.5], width: 2, depth: 1.4, thickness: 0.2, angle_deg: 270}
  - {type: l_shape, corner: [8, 7], length_a: 1.6, length_b: 1.6, thickness: 0.25, angle_deg: 90}
  - {type: bowl, center: [11.5, 9], radius: 0.8, thickness: 0.22, span_deg: 180, angle_deg: 200}
  - {type: circle, center: [3, 3.2], radius: 0.45}
  - {type: ngon, center: [12.5, 3], radius: 0.7, sides: 6}
dynamic_obstacles:
  - name: ball_1
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [6.5, 3.5]
    motion: {kind: bounce}
  - name: ball_2
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [2.5, 12.5]
    motion: {kind: bounce}
  - name: ball_3
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [13, 13]
    motion: {kind: bounce}
  - name: walker_1
    shape: {type: rectangle, width: 0.3, height: 0.3}
    position: [7, 12.5]
    motion: {kind: random_walk}
  - name: walker_2
    shape: {type: ngon, radius: 0.25, sides: 4}
    position: [13, 6.5]
    motion: {kind: random_walk}
  - name: door_guard
    shape: {type: circle, radius: 0.2, segments: 12}
    motion: {kind: patrol, waypoints: [[2, 6.4], [9.5, 6.4]], loop: false}
  - name: loop
    shape: {type: ngon, radius: 0.25, sides: 6}
    motion: {kind: patrol, waypoints: [[11.5, 12], [13.5, 12], [13.5, 14], [11.5, 14]]}
  - name: orbit
    shape: {type: circle, radius: 0.3, segments: 12}
    motion: {kind: keyframes, period: 15, keyframes: [[0, 8, 2], [5, 10.5, 1.2], [10, 9.8, 3.8]]}
randomisation:
  static: {xy: 0.3, angle_deg: 10}
  dynamic: {xy: 0.8, speed: [0.2, 1], heading_deg: [0, 360]}
  extra_static:
    count: [3, 6]
    region: [1, 6.5, 14, 14]
    gap: 0.6
    shapes:
      - {type: circle, radius: [0.15, 0.3], segments: 12}
      - {type: rectangle, width: [0.3, 0.5], height: [0.3, 0.5]}
      - {type: ngon, radius: [0.2, 0.35], sides: [3, 6]}
