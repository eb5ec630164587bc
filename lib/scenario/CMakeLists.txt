# The scenario file: its schema (every key, its default and rule), its checks, and its mapping
# to the model values the parts are built from (docs/scenario.md).
efish_module(scenario
  SOURCES src/scenario.cpp src/mapping.cpp
  DEPS efish::bem3d efish::config efish::model efish::contact efish::electric efish::dynamics efish::hydro efish::control)
