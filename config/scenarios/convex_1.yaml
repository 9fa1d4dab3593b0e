# convex_1: one of the paper's 20 environments (category convex).
# Paper Table 1 optimal length 13.12; ours (seed 0 / mean of seeds 0..99): 13.11 / 13.12 m.
# Format: docs/scenarios.md and config/scenarios/example_annotated.yaml.
name: convex_1
category: convex
description: >-
  Sparse convex obstacles (circles, rectangles, a triangle, a pentagon, a quadrilateral) around
  the diagonal from start to goal; two bouncing balls, a random-walking box and a patrolling
  hexagon.
bounds: [0, 0, 15, 15]
start: {x: 1.5, y: 1.5, theta_deg: 45}
goal: {x: 10.65, y: 10.65, tolerance: 0.3}
time_limit: 75  # [s] about 4 x optimal / (1 m/s) + 20 s
static_obstacles:
  - {type: circle, center: [4, 4.3], radius: 0.6}
  - {type: rectangle, center: [6.5, 5.5], width: 1.2, height: 0.7, angle_deg: 30}
  - {type: ngon, center: [5.3, 7.6], radius: 0.6, sides: 5}
  - {type: circle, center: [8, 8.2], radius: 0.5}
  - {type: ngon, center: [8.6, 5.2], radius: 0.7, sides: 3, angle_deg: 90}
  - {type: rectangle, center: [2.8, 7], width: 0.8, height: 0.8, angle_deg: 45}
  - {type: circle, center: [10.9, 7.5], radius: 0.45}
  - {type: polygon, points: [[6, 10.5], [7.2, 10.2], [7.4, 11.2], [6.4, 11.6]]}
dynamic_obstacles:
  - name: ball_1
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [6, 2.5]
    motion: {kind: bounce}
  - name: ball_2
    shape: {type: circle, radius: 0.3, segments: 12}
    position: [3, 10.5]
    motion: {kind: bounce}
  - name: box_1
    shape: {type: rectangle, width: 0.5, height: 0.4}
    position: [11.5, 3.5]
    motion: {kind: random_walk, turn_rate: 0.8}
  - name: shuttle
    shape: {type: ngon, radius: 0.3, sides: 6}
    motion: {kind: patrol, waypoints: [[12.8, 13], [12.8, 5]], loop: false}
randomisation:
  static: {xy: 0.4, angle_deg: 20}
  dynamic: {xy: 0.8, speed: [0.2, 1], heading_deg: [0, 360]}
