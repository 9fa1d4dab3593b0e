# mix_2: one of the paper's 20 environments (category mix).
# Paper Table 1 optimal length 12.04; ours (seed 0 / mean of seeds 0..99): 12.06 / 12.03 m.
# Format: docs/scenarios.md and config/scenarios/example_annotated.yaml.
name: mix_2
category: mix
description: >-
  Left to right past a bowl that faces the start, through a 0.75 m slot between two walls, then
  among convex shapes; ten movers with every motion model (bounce, random walk, patrol,
  keyframes).
bounds: [0, 0, 15, 15]
start: {x: 1.5, y: 7.5, theta_deg: 0}
goal: {x: 13.35, y: 7.5, tolerance: 0.3}
time_limit: 70  # [s] about 4 x optimal / (1 m/s) + 20 s
static_obstacles:
  - {type: bowl, center: [4.8, 7.9], radius: 0.8, thickness: 0.25, span_deg: 160, angle_deg: 180}
  - {type: wall, from: [8, 1.5], to: [8, 7], thickness: 0.3, fixed: true}
  - {type: wall, from: [8, 7.75], to: [8, 13.5], thickness: 0.3, fixed: true}
  - {type: circle, center: [10.5, 6.2], radius: 0.5}
  - {type: ngon, center: [11.2, 9], radius: 0.5, sides: 5}
  - {type: l_shape, corner: [2, 8.8], length_a: 2, length_b: 1.5, thickness: 0.25}
  - {type: rectangle, center: [4, 3.5], width: 1.5, height: 0.6, angle_deg: 20}
dynamic_obstacles:
  - name: ball_1
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [3, 1.5]
    motion: {kind: bounce}
  - name: ball_2
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [12, 12.5]
    motion: {kind: bounce}
  - name: ball_3
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [12, 2.5]
    motion: {kind: bounce}
  - name: ball_4
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [6, 13.5]
    motion: {kind: bounce}
  - name: walker_1
    shape: {type: ngon, radius: 0.25, sides: 5}
    position: [6, 10.5]
    motion: {kind: random_walk}
  - name: walker_2
    shape: {type: rectangle, width: 0.35, height: 0.3}
    position: [10, 3.5]
    motion: {kind: random_walk}
  - name: walker_3
    shape: {type: ngon, radius: 0.2, sides: 3}
    position: [13.5, 10.5]
    motion: {kind: random_walk}
  - name: gate
    shape: {type: rectangle, width: 0.3, height: 0.3}
    motion: {kind: patrol, waypoints: [[9.5, 3], [9.5, 12]], loop: false}
  - name: orbit_1
    shape: {type: circle, radius: 0.3, segments: 12}
    motion: {kind: keyframes, period: 15, keyframes: [[0, 11, 13.5], [5, 14, 13], [10, 13.5, 11]]}
  - name: orbit_2
    shape: {type: circle, radius: 0.2, segments: 12}
    motion: {kind: keyframes, period: 12, keyframes: [[0, 2.5, 12.5], [4, 6.5, 12], [8, 4.5, 10]]}
randomisation:
  static: {xy: 0.3, angle_deg: 10}
  dynamic: {xy: 0.8, speed: [0.2, 1.2], heading_deg: [0, 360]}
