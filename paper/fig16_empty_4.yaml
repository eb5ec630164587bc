# Fig. 16: closed-loop swim from start 4 in the tank, empty.
schema_version: 1
name: fig16_empty_4
tank: {shape: rectangle, center_m: [0.0, 0.0], size_m: [2.0, 1.5]}
robot: {start: {position_m: [0.0, 0.5], heading_deg: -30}}
control: {mode: closed_loop}
simulation: {duration_s: 60.0}
