# The 3-D electric model (docs/bem3d.md): the Electro-AmphiBot at its start pose in the default
# 2 m x 1.5 m tank of 0.3 m of water (walls, floor and free surface insulating), its axis half way
# up. `efish currents` prints the five electrode currents in amperes, with no eta.
schema_version: 1
name: currents_3d
tank: {shape: rectangle, center_m: [0.0, 0.0], size_m: [2.0, 1.5], depth_m: 0.3}
robot:
  start: {position_m: [-0.6, 0.0], heading_deg: 0.0, depth_m: 0.15}
electric:
  model: 3d
  mesh_3d: {robot_element_size_m: 0.008, tank_element_size_m: 0.12, tank_focus_element_size_m: 0.03}
control: {correction: false}
