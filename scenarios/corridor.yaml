# A ring corridor (a scene of the survival study, docs/simulator.md): the default 2 m x 1.5 m tank
# with an insulating 1.0 m x 0.5 m island in its middle, so that the water is a loop 0.5 m wide
# all round, about the robot's tightest turning circle. The default scenario's closed loop.
schema_version: 1
name: corridor
tank: {shape: rectangle, center_m: [0.0, 0.0], size_m: [2.0, 1.5]}
objects:
  - {name: island, shape: rectangle, center_m: [0.0, 0.0], size_m: [1.0, 0.5], material: insulating}
robot:
  start: {position_m: [-0.2, 0.5], heading_deg: 0.0}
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
