# Fig. 10, 11, 13: preset turn in a corner. Straight to C (t = 5 s), then constant curvature
# 20 deg to the right (efish: alpha = -20 deg; alpha > 0 turns left) until E (t = 11 s), then
# straight again. No object.
schema_version: 1
name: corner_turn
tank: {shape: rectangle, center_m: [0.0, 0.0], size_m: [2.0, 1.5]}
robot:
  start: {position_m: [-0.6, 0.45], heading_deg: 0.0}
control:
  mode: open_loop
  correction: true
  schedule:
    - {t_s: 5.0, curvature_deg: -20.0}
    - {t_s: 11.0, curvature_deg: 0.0}
simulation: {duration_s: 16.0}
