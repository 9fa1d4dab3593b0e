# concave_1: one of the paper's 20 environments (category concave).
# Paper Table 1 optimal length 12.90; ours (seed 0 / mean of seeds 0..99): 12.88 / 12.93 m.
# Format: docs/scenarios.md and config/scenarios/example_annotated.yaml.
name: concave_1
category: concave
description: >-
  Two U-traps and a bowl open towards the start on the diagonal, plus an L-shape: the straight
  way to the goal runs into their pockets. Bouncing and patrolling obstacles move between them.
bounds: [0, 0, 15, 15]
start: {x: 1.5, y: 1.5, theta_deg: 45}
goal: {x: 10.15, y: 10.15, tolerance: 0.3}
time_limit: 75  # [s] about 4 x optimal / (1 m/s) + 20 s
static_obstacles:
  - {type: u_trap, center: [4.6, 4.6], width: 2.4, depth: 1.6, thickness: 0.25, angle_deg: 225}
  - {type: bowl, center: [8, 7.7], radius: 1, thickness: 0.25, span_deg: 180, angle_deg: 225}
  - {type: l_shape, corner: [5.5, 9], length_a: 1.8, length_b: 1.4, thickness: 0.3}
  - {type: u_trap, center: [11.5, 4], width: 1.6, depth: 1.2, thickness: 0.2, angle_deg: 180}
  - {type: circle, center: [3, 9.5], radius: 0.5}
dynamic_obstacles:
  - name: ball_1
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [7.5, 3]
    motion: {kind: bounce}
  - name: ball_2
    shape: {type: circle, radius: 0.3, segments: 12}
    position: [12.5, 7.5]
    motion: {kind: bounce}
  - name: guard
    shape: {type: rectangle, width: 0.4, height: 0.4}
    motion: {kind: patrol, waypoints: [[2, 12.5], [8, 12.5]], loop: false}
  - name: walker
    shape: {type: ngon, radius: 0.25, sides: 5}
    position: [13, 12.5]
    motion: {kind: random_walk}
randomisation:
  static: {xy: 0.3, angle_deg: 10}
  dynamic: {xy: 0.8, speed: [0.2, 1], heading_deg: [0, 360]}
