# Fig. 7 and 9: straight swim toward the wall (nu = 0.8 Hz, A = 25 deg, k = 0.5, alpha = 0,
# gamma = 0.04 S/m) past two insulating cylinders: A on the right of the path, B on the left.
# Geometry (not given by the paper): 2 m x 1.5 m tank, robot starts 1.55 m from the wall at x = 1.
schema_version: 1
name: straight
tank: {shape: rectangle, center_m: [0.0, 0.0], size_m: [2.0, 1.5]}
objects:
  - {name: A, shape: circle, center_m: [-0.3, -0.11], radius_m: 0.04, material: insulating}
  - {name: B, shape: circle, center_m: [0.45, 0.11], radius_m: 0.04, material: insulating}
robot:
  start: {position_m: [-0.55, 0.0], heading_deg: 0.0}
  gait: {amplitude_deg: 25.0, frequency_hz: 0.8, wave_number: 0.5, curvature_deg: 0.0}
control: {mode: open_loop, correction: false}
simulation: {duration_s: 14.0}
