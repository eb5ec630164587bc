efish_module(control
  SOURCES src/cpg.cpp src/pd.cpp src/sensing.cpp
  DEPS efish::core)
