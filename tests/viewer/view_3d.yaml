# The browser test's 3-D run (tests/viewer/test_view_browser.mjs): the robot in open loop beside
# an insulating sphere, 0.3 s, on a coarse mesh (the page is under test here, not the BEM).
schema_version: 1
name: view_3d
tank: {shape: rectangle, center_m: [0.0, 0.0], size_m: [1.0, 0.8], depth_m: 0.3}
objects:
  - {name: ball, shape: sphere, center_m: [-0.2, 0.12, 0.15], radius_m: 0.05}
robot:
  start: {position_m: [-0.1, 0.0], heading_deg: 180.0, depth_m: 0.15}
electric:
  model: 3d
  mesh_3d: {robot_element_size_m: 0.02, tank_element_size_m: 0.2, tank_focus_element_size_m: 0.1,
            object_element_size_m: 0.03, accuracy: 0.09}
control: {correction: false, mode: open_loop}
simulation: {duration_s: 0.3}
