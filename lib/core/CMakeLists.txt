configure_file(src/version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/version.cpp @ONLY)
efish_module(core
  SOURCES src/polyline.cpp src/io.cpp src/convergence.cpp src/progress.cpp src/stop_signals.cpp src/threads.cpp
          ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  DEPS Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_DEPS OpenMP::OpenMP_CXX)
