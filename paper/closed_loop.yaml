# The base of the paper's closed-loop runs (figs. 14-16 and the survival study; paper/runs.yaml
# lists them, each with its own start pose and objects): the robot in the empty 2 m x 1.5 m
# tank, steered by the looming law.
schema_version: 1
name: closed_loop
tank: {shape: rectangle, center_m: [0.0, 0.0], size_m: [2.0, 1.5]}
robot: {start: {position_m: [-0.5, 0.0], heading_deg: 0}}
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
# Solid walls and objects (docs/contact.md): a touch is counted and the run goes on, its currents
# solved at every tick. The paper's runs end when the head leaves the tank; with `contact: stop`
# (no contact forces) a run here ends at the first touch, as a body across a wall has no
# electric solution.
simulation: {duration_s: 60.0, contact: slide}
