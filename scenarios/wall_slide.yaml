# Solid walls (docs/contact.md): the default scenario's closed loop, started 0.1 m from the right
# wall and heading into it, with simulation.contact: slide. The robot meets the wall before its
# electric sense can turn it; the contact forces keep the whole body in the tank while it slides
# along the wall and swims on, and the electric solve goes on while it touches.
schema_version: 1
name: wall_slide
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
  start: {position_m: [0.9, 0.2], heading_deg: 20.0}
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
  dt_s: 0.001
  contact: slide
