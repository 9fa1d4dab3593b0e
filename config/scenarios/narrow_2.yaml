# narrow_2: one of the paper's 20 environments (category narrow).
# Paper Table 1 optimal length 14.94; ours (seed 0 / mean of seeds 0..99): 14.95 / 14.95 m.
# Format: docs/scenarios.md and config/scenarios/example_annotated.yaml.
name: narrow_2
category: narrow
description: >-
  Two rooms joined by a single 5 m long corridor 0.75 m wide; the robot must find the corridor
  mouth and drive its length while obstacles bounce in both rooms.
bounds: [0, 0, 15, 15]
start: {x: 1.5, y: 3.82, theta_deg: 0}
goal: {x: 13.5, y: 11, tolerance: 0.3}
time_limit: 80  # [s] about 4 x optimal / (1 m/s) + 20 s
static_obstacles:
  - {type: wall, from: [5, 0], to: [5, 7.125], thickness: 0.2, fixed: true}
  - {type: wall, from: [5, 7.875], to: [5, 15], thickness: 0.2, fixed: true}
  - {type: wall, from: [10, 0], to: [10, 7.125], thickness: 0.2, fixed: true}
  - {type: wall, from: [10, 7.875], to: [10, 15], thickness: 0.2, fixed: true}
  - {type: wall, from: [5, 7.025], to: [10, 7.025], thickness: 0.2, fixed: true}
  - {type: wall, from: [5, 7.975], to: [10, 7.975], thickness: 0.2, fixed: true}
  - {type: circle, center: [3, 9], radius: 0.5}
  - {type: ngon, center: [12, 5.5], radius: 0.6, sides: 4, angle_deg: 20}
  - {type: rectangle, center: [2.5, 12.5], width: 1.2, height: 0.6}
dynamic_obstacles:
  - name: ball_1
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [2.5, 1.5]
    motion: {kind: bounce}
  - name: ball_2
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [3, 13]
    motion: {kind: bounce}
  - name: ball_3
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [12, 2]
    motion: {kind: bounce}
  - name: ball_4
    shape: {type: circle, radius: 0.25, segments: 12}
    position: [12, 13.5]
    motion: {kind: bounce}
  - name: walker
    shape: {type: ngon, radius: 0.25, sides: 5}
    position: [7.5, 12]
    motion: {kind: random_walk}
  - name: patrol
    shape: {type: rectangle, width: 0.3, height: 0.3}
    motion: {kind: patrol, waypoints: [[6, 3], [9, 3]], loop: false}
randomisation:
  static: {xy: 0.4, angle_deg: 20}
  dynamic: {xy: 0.8, speed: [0.2, 1], heading_deg: [0, 360]}
