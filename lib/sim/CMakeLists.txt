efish_module(sim
  SOURCES src/schema.cpp src/scenario.cpp src/robot_geometry.cpp src/electric_scene.cpp src/amphibot.cpp src/free_space.cpp src/parts.cpp src/simulator.cpp
  DEPS efish::core efish::bem efish::dynamics efish::hydro efish::control yaml-cpp)
