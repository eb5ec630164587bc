# A conducting cylinder in the default tank (a scene of the survival study, docs/simulator.md):
# the survival study's object A (r = 8 cm at x = 0.3 m), made of metal. It raises the currents
# on its side where an insulator lowers them, so a law that reads only drops, or that turns
# away from the lower side current, steers into it. The default scenario's closed loop.
schema_version: 1
name: conductor
tank: {shape: rectangle, center_m: [0.0, 0.0], size_m: [2.0, 1.5]}
objects:
  - {name: A, shape: circle, center_m: [0.3, 0.0], radius_m: 0.08, material: conducting}
robot:
  start: {position_m: [-0.5, 0.0], heading_deg: 0.0}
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
