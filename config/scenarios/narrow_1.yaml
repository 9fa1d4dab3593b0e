# narrow_1: one of the paper's 20 environments (category narrow).
# Paper Table 1 optimal length 20.61; ours (seed 0 / mean of seeds 0..99): 20.50 / 20.56 m.
# Format: docs/scenarios.md and config/scenarios/example_annotated.yaml.
name: narrow_1
category: narrow
description: >-
  Two walls span the world; each has one 0.7 m passage (the robot's circumcircle is 0.42 m
  across). The passages are offset so the path zig-zags through both; obstacles move in each of
  the three strips.
bounds: [0, 0, 15, 15]
start: {x: 1.5, y: 1.5, theta_deg: 45}
goal: {x: 13.5, y: 13.5, tolerance: 0.3}
time_limit: 105  # [s] about 4 x optimal / (1 m/s) + 20 s
static_obstacles:
  - {type: wall, from: [0, 5], to: [7.45, 5], thickness: 0.3, fixed: true}
  - {type: wall, from: [8.15, 5], to: [15, 5], thickness: 0.3, fixed: true}
  - {type: wall, from: [0, 10], to: [5.95, 10], thickness: 0.3, fixed: true}
  - {type: wall, from: [6.65, 10], to: [15, 10], thickness: 0.3, fixed: true}
  - {type: circle, center: [4, 3], radius: 0.4}
  - {type: rectangle, center: [10.5, 7.5], width: 1, height: 0.8}
  - {type: ngon, center: [10, 12.5], radius: 0.5, sides: 5}
  - {type: ngon, center: [3.5, 7.5], radius: 0.5, sides: 3}
dynamic_obstacles:
  - name: ball_1
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [12, 2.5]
    motion: {kind: bounce}
  - name: ball_2
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [2.5, 8.5]
    motion: {kind: random_walk}
  - name: strip_2
    shape: {type: rectangle, width: 0.35, height: 0.3}
    position: [12.5, 8]
    motion: {kind: bounce}
  - name: guard
    shape: {type: rectangle, width: 0.3, height: 0.3}
    motion: {kind: patrol, waypoints: [[2, 12.5], [8, 12.5]], loop: false}
randomisation:
  static: {xy: 0.5, angle_deg: 20}
  dynamic: {xy: 0.8, speed: [0.2, 1], heading_deg: [0, 360]}
