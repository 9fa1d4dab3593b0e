# concave_4: one of the paper's 20 environments (category concave).
# Paper Table 1 optimal length 7.56; ours (seed 0 / mean of seeds 0..99): 7.63 / 7.59 m.
# Format: docs/scenarios.md and config/scenarios/example_annotated.yaml.
name: concave_4
category: concave
description: >-
  A short run blocked by one U-trap whose pocket faces the start, flanked by two bowls: the
  shortest concave-trap problem of the set.
bounds: [0, 2, 13, 13]
start: {x: 3, y: 7.5, theta_deg: 0}
goal: {x: 9.85, y: 7.5, tolerance: 0.3}
time_limit: 55  # [s] about 4 x optimal / (1 m/s) + 20 s
static_obstacles:
  - {type: u_trap, center: [6.6, 7.5], width: 2.6, depth: 1.6, thickness: 0.25, angle_deg: 180}
  - {type: bowl, center: [6.5, 11.2], radius: 0.7, thickness: 0.2, span_deg: 180, angle_deg: 180}
  - {type: bowl, center: [6.5, 3.8], radius: 0.7, thickness: 0.2, span_deg: 180, angle_deg: 180}
  - {type: circle, center: [10.5, 10.5], radius: 0.5}
dynamic_obstacles:
  - name: ball_1
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [9.5, 11.8]
    motion: {kind: bounce}
  - name: ball_2
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [9.5, 3.2]
    motion: {kind: bounce}
  - name: sweeper
    shape: {type: rectangle, width: 0.4, height: 0.3}
    motion: {kind: patrol, waypoints: [[11.8, 3], [11.8, 12]], loop: false}
randomisation:
  static: {xy: 0.25, angle_deg: 8}
  dynamic: {xy: 0.8, speed: [0.2, 0.8], heading_deg: [0, 360]}
