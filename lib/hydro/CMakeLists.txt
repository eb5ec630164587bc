efish_module(hydro
  SOURCES src/fluid.cpp
  DEPS efish::dynamics)
