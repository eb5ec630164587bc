efish_module(control
  SOURCES src/cpg.cpp src/pd.cpp src/sensing.cpp src/sensorimotor.cpp
  DEPS efish::core)
