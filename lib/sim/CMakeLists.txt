efish_module(sim
  SOURCES src/schema.cpp src/scenario.cpp
  DEPS efish::core efish::bem efish::dynamics efish::hydro efish::control yaml-cpp)
