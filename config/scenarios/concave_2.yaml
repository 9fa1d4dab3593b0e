# concave_2: one of the paper's 20 environments (category concave).
# Paper Table 1 optimal length 13.38; ours (seed 0 / mean of seeds 0..99): 13.56 / 13.39 m.
# Format: docs/scenarios.md and config/scenarios/example_annotated.yaml.
name: concave_2
category: concave
description: >-
  A deep, wide U-trap faces the robot head-on: the goal lies straight behind its back wall, so a
  greedy robot drives into the pocket. Bowls and an L at the sides; movers cross in front of the
  trap.
bounds: [0, 0, 15, 15]
start: {x: 7.5, y: 1.5, theta_deg: 90}
goal: {x: 7.5, y: 12.7, tolerance: 0.3}
time_limit: 75  # [s] about 4 x optimal / (1 m/s) + 20 s
static_obstacles:
  - {type: u_trap, center: [7.5, 7.2], width: 6, depth: 3.4, thickness: 0.3, angle_deg: 270}
  - {type: bowl, center: [2.5, 10.5], radius: 0.9, thickness: 0.25, span_deg: 200, angle_deg: -45}
  - {type: bowl, center: [12.5, 10.5], radius: 0.9, thickness: 0.25, span_deg: 200, angle_deg: 225}
  - {type: l_shape, corner: [11.5, 0.8], length_a: 1.5, length_b: 1.5, thickness: 0.25, angle_deg: 90}
  - {type: circle, center: [2.5, 6.5], radius: 0.5}
dynamic_obstacles:
  - name: crosser_1
    shape: {type: circle, radius: 0.3, segments: 12}
    motion: {kind: patrol, waypoints: [[1.5, 4], [13.5, 4]], loop: false}
  - name: ball_1
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [1.5, 13.5]
    motion: {kind: bounce}
  - name: ball_2
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [13.5, 13.5]
    motion: {kind: bounce}
  - name: in_trap
    shape: {type: rectangle, width: 0.35, height: 0.35}
    position: [7.5, 7.2]
    motion: {kind: random_walk}
  - name: ball_3
    shape: {type: circle, radius: 0.2, segments: 12}
    position: [12, 6]
    motion: {kind: bounce}
randomisation:
  static: {xy: 0.3, angle_deg: 8}
  dynamic: {xy: 0.8, speed: [0.2, 1], heading_deg: [0, 360]}
