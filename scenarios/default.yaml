# Default scenario: the Electro-AmphiBot in a 2 m x 1.5 m insulating tank with one insulating
# cylinder on its way (obstacle avoidance). Every key and its default: docs/scenario.md.
schema_version: 1
name: default
water:
  conductivity_S_m: 0.04
tank:
  shape: rectangle
  center_m: [0.0, 0.0]
  size_m: [2.0, 1.5]
objects:
  - name: A
    shape: circle
    center_m: [0.1, -0.12]
    radius_m: 0.05
    material: insulating
robot:
  start: {position_m: [-0.6, 0.0], heading_deg: 0.0}
  gait: {amplitude_deg: 25.0, frequency_hz: 0.8, wave_number: 0.5, curvature_deg: 0.0}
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
simulation:
  duration_s: 60.0
  dt_s: 0.001
  # Solid walls and object (docs/contact.md): a touch is counted and the run goes on, the
  # currents solved at every tick. `contact: stop` is the paper's (the run ends at a touch).
  contact: slide
