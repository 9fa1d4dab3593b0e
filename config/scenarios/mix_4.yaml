# mix_4: one of the paper's 20 environments (category mix).
# Paper Table 1 optimal length 23.20; ours (seed 0 / mean of seeds 0..99): 23.54 / 22.80 m.
# Format: docs/scenarios.md and config/scenarios/example_annotated.yaml.
name: mix_4
category: mix
description: >-
  The paper's showcase (Fig. 7): from (0, 0) to (15, 15) among 25 static obstacles of every shape
  (10 placed, 15 drawn at random per run) and 25 moving ones (8 placed, 17 drawn at random,
  speeds 0.2-1.5 m/s).
bounds: [-1, -1, 16, 16]
start: {x: 0, y: 0, theta_deg: 45}
goal: {x: 15, y: 15, tolerance: 0.3}
time_limit: 115  # [s] about 4 x optimal / (1 m/s) + 20 s
static_obstacles:
  - {type: u_trap, center: [4, 4.5], width: 2, depth: 1.4, thickness: 0.2, angle_deg: 225}
  - {type: bowl, center: [10, 10.5], radius: 0.9, thickness: 0.22, span_deg: 180, angle_deg: 225}
  - {type: l_shape, corner: [7, 3], length_a: 2, length_b: 1.5, thickness: 0.25, angle_deg: 90}
  - {type: l_shape, corner: [3, 9], length_a: 1.5, length_b: 2, thickness: 0.25}
  - {type: rectangle, center: [7.5, 7.5], width: 7.5, height: 0.4, angle_deg: -45}
  - {type: ngon, center: [12.5, 6], radius: 0.8, sides: 5}
  - {type: circle, center: [6, 12.5], radius: 0.6}
  - {type: ngon, center: [13, 13], radius: 0.5, sides: 3}
  - {type: rectangle, center: [1, 12], width: 1, height: 1, angle_deg: 30}
  - {type: circle, center: [13.5, 1.5], radius: 0.7}
dynamic_obstacles:
  - name: patrol_1
    shape: {type: rectangle, width: 0.4, height: 0.3}
    motion: {kind: patrol, waypoints: [[1.5, 14.6], [8, 14.6]], loop: false}
  - name: patrol_2
    shape: {type: rectangle, width: 0.3, height: 0.3}
    motion: {kind: patrol, waypoints: [[15.2, 2], [15.2, 12]], loop: false}
  - name: orbit_1
    shape: {type: circle, radius: 0.3, segments: 12}
    motion: {kind: keyframes, period: 16, keyframes: [[0, 9.5, 3.5], [4, 12, 4], [8, 11, 2]]}
  - name: orbit_2
    shape: {type: circle, radius: 0.25, segments: 12}
    motion: {kind: keyframes, period: 12, keyframes: [[0, 8.5, 13.8], [4, 11.5, 12.8], [8, 10.5, 15]]}
  - name: ball_1
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [11, 2.5]
    motion: {kind: bounce}
  - name: ball_2
    shape: {type: circle, radius: 0.3, segments: 12}
    position: [2.5, 11]
    motion: {kind: bounce}
  - name: walker_1
    shape: {type: ngon, radius: 0.25, sides: 5}
    position: [12, 11]
    motion: {kind: random_walk}
  - name: walker_2
    shape: {type: ngon, radius: 0.25, sides: 6}
    position: [5, 7.5]
    motion: {kind: random_walk}
randomisation:
  static: {xy: 0.4, angle_deg: 20}
  dynamic: {xy: 0.5, speed: [0.2, 1.5], heading_deg: [0, 360]}
  extra_static:
    count: [15, 15]
    region: [0.5, 0.5, 14.5, 14.5]
    gap: 0.5
    shapes:
      - {type: circle, radius: [0.15, 0.3], segments: 12}
      - {type: rectangle, width: [0.3, 0.5], height: [0.3, 0.5]}
      - {type: ngon, radius: [0.2, 0.35], sides: [3, 6]}
      - {type: u_trap, width: [1, 1.4], depth: [0.8, 1], thickness: 0.15}
      - {type: l_shape, length_a: [0.8, 1.2], length_b: [0.8, 1.2], thickness: 0.15}
  extra_dynamic:
    count: [17, 17]
    region: [0, 0, 15, 15]
    motions: [bounce, random_walk]
    speed: [0.2, 1.5]
    shapes:
      - {type: circle, radius: [0.15, 0.3], segments: 12}
      - {type: rectangle, width: [0.3, 0.5], height: [0.25, 0.4]}
      - {type: ngon, radius: [0.2, 0.3], sides: [3, 5]}
