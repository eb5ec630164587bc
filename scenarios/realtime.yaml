# Real-time benchmark of the networked framework (issue 8): the robot circles in the tank for
# 60 s (open loop, constant curvature), about 1000 BEM elements, electric update at 20 Hz.
#   efish serve all scenarios/realtime.yaml --out out/realtime     (clock: realtime)
schema_version: 1
name: realtime
tank: {shape: rectangle, center_m: [0, 0], size_m: [2.0, 1.5]}
robot:
  start: {position_m: [0.0, -0.35], heading_deg: 0}
  gait: {amplitude_deg: 25, frequency_hz: 0.8, wave_number: 0.5, curvature_deg: 25}
electric: {rate_hz: 20, element_size_m: 0.01, robot_element_size_m: 0.004}
control: {mode: open_loop}
simulation: {duration_s: 60, dt_s: 0.001}
network: {clock: realtime}
