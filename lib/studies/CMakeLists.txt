# Studies as a library (options in, files and a summary out): one scenario run and its outputs,
# field maps, the paper's sequence and the survival study. The efish tool only calls them.
efish_module(studies
  SOURCES src/run_outputs.cpp src/field_map.cpp src/paper.cpp src/paper_report.cpp src/eta.cpp
    src/sweep.cpp src/currents.cpp
  DEPS efish::sim efish::electric efish::config nlohmann_json::nlohmann_json
  PRIVATE_DEPS OpenMP::OpenMP_CXX)
