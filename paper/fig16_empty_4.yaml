# Fig. 16: closed-loop swim from start 4 in the tank, empty.
schema_version: 1
name: fig16_empty_4
tank: {shape: rectangle, center_m: [0.0, 0.0], size_m: [2.0, 1.5]}
robot: {start: {position_m: [0.0, 0.5], heading_deg: -30}}
control:
  mode: closed_loop
  # The looming law (docs/control.md, docs/simulator.md): c_h from the drop of the front/side
  # contrast over the last period, turns latched for one period, up to 60 deg of curvature,
  # a dead zone of 0.05 and beta_h -14000 (survival study with the object: 33/40 runs over
  # four sets of start poses; beta_h -7000 kept 15/20 on the two it was tuned on).
  baseline: lagged
  front_term: contrast
  beta_h: -14000
  max_curvature_deg: 60
  hold_turn_periods: 1
  dead_zone: 0.05
# Runs end when the head leaves the tank (the paper), not when the body touches a wall.
simulation: {duration_s: 60.0, stop_on_contact: false}
