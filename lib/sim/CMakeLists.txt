# Scenario files -> model values, the three parts of the coupled simulator and its loop.
efish_module(sim
  SOURCES src/scenario.cpp src/mapping.cpp src/parts.cpp src/coupled_loop.cpp src/simulator.cpp src/exploration.cpp
  DEPS efish::bem efish::config efish::model efish::contact efish::electric efish::dynamics efish::hydro efish::control)
