# Fig. 16: closed-loop swim from start 3 in the tank, empty.
schema_version: 1
name: fig16_empty_3
tank: {shape: rectangle, center_m: [0.0, 0.0], size_m: [2.0, 1.5]}
robot: {start: {position_m: [-0.4, -0.4], heading_deg: 20}}
control: {mode: closed_loop}
simulation: {duration_s: 60.0}
