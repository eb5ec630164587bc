# Three objects in the default 2 m x 1.5 m tank (a scene of the survival study, docs/simulator.md):
# two insulators (a small cylinder and a rotated block) and a conducting cylinder, which raises
# the currents where an insulator lowers them. The default scenario's closed loop.
schema_version: 1
name: three_objects
tank: {shape: rectangle, center_m: [0.0, 0.0], size_m: [2.0, 1.5]}
objects:
  - {name: A, shape: circle, center_m: [-0.35, 0.3], radius_m: 0.05, material: insulating}
  - {name: B, shape: rectangle, center_m: [0.4, -0.3], size_m: [0.16, 0.08], angle_deg: 30.0,
     material: insulating}
  - {name: C, shape: circle, center_m: [0.45, 0.35], radius_m: 0.06, material: conducting}
robot:
  start: {position_m: [-0.6, -0.3], heading_deg: 0.0}
control:
  mode: closed_loop
  baseline: lagged
  front_term: contrast
  beta_h: -14000
  max_curvature_deg: 60
  hold_turn_periods: 1
  dead_zone: 0.05
simulation:
  duration_s: 60.0
  contact: slide
