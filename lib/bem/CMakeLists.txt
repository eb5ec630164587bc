efish_module(bem
  SOURCES src/kernels.cpp src/mesh.cpp src/solver.cpp src/quadratic.cpp
  DEPS efish::core)
