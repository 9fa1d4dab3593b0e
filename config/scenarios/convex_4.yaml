# convex_4: one of the paper's 20 environments (category convex).
# Paper Table 1 optimal length 13.01; ours (seed 0 / mean of seeds 0..99): 13.02 / 13.05 m.
# Format: docs/scenarios.md and config/scenarios/example_annotated.yaml.
name: convex_4
category: convex
description: >-
  Few large convex blocks (long rectangles, a big pentagon, a triangle) that force wide detours;
  obstacles patrol the gaps between them and bounce around.
bounds: [0, 0, 15, 15]
start: {x: 1.5, y: 13.5, theta_deg: -45}
goal: {x: 11.15, y: 5.1, tolerance: 0.3}
time_limit: 75  # [s] about 4 x optimal / (1 m/s) + 20 s
static_obstacles:
  - {type: ngon, center: [6.6, 8.6], radius: 1.3, sides: 5, angle_deg: 18}
  - {type: rectangle, center: [4, 9.5], width: 3, height: 0.8, angle_deg: -10}
  - {type: rectangle, center: [9.3, 6], width: 0.8, height: 3.2, angle_deg: 20}
  - {type: ngon, center: [10.5, 10.5], radius: 1.1, sides: 3, angle_deg: 30}
  - {type: rectangle, center: [4.5, 4], width: 2.5, height: 1.2, angle_deg: 35}
  - {type: circle, center: [12.5, 7.2], radius: 0.8}
dynamic_obstacles:
  - name: gate_1
    shape: {type: rectangle, width: 0.4, height: 0.4}
    motion: {kind: patrol, waypoints: [[7.8, 11.5], [12.5, 13]], loop: false}
  - name: gate_2
    shape: {type: ngon, radius: 0.3, sides: 4}
    motion: {kind: patrol, waypoints: [[7.5, 5], [7.5, 2]], loop: false}
  - name: ball_1
    shape: {type: circle, radius: 0.3, segments: 12}
    position: [2, 6.5]
    motion: {kind: bounce}
  - name: ball_2
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [13, 11]
    motion: {kind: bounce}
  - name: ball_3
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [7, 13]
    motion: {kind: bounce}
  - name: walker
    shape: {type: rectangle, width: 0.5, height: 0.3}
    position: [13, 2]
    motion: {kind: random_walk}
  - name: loop
    shape: {type: circle, radius: 0.25, segments: 12}
    motion: {kind: patrol, waypoints: [[11, 1.2], [14, 1.2], [14, 4.5]], loop: true}
randomisation:
  static: {xy: 0.4, angle_deg: 15}
  dynamic: {xy: 0.8, speed: [0.2, 1], heading_deg: [0, 360]}
