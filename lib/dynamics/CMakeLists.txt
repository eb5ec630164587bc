efish_module(dynamics
  SOURCES src/chain.cpp src/algorithms.cpp src/integrator.cpp
  DEPS efish::core)
