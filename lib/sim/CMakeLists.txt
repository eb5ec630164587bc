# The three parts of the coupled simulator (swimming, electric, sensorimotor) and its loop, built
# from a scenario.
efish_module(sim
  SOURCES src/parts.cpp src/coupled_loop.cpp src/simulator.cpp src/exploration.cpp
  DEPS efish::scenario efish::bem efish::config efish::model efish::contact efish::electric efish::dynamics efish::hydro efish::control)
