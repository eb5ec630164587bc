# The viewer (docs/viewer.md): a run's frames as the page draws them (the robot's outline at every
# tick, the scene, the traces) and the loopback HTTP server that serves the page, a finished
# run's frames and a live run's stream (Server-Sent Events).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
efish_module(viewer
  SOURCES src/frames.cpp src/server.cpp
  DEPS efish::sim nlohmann_json::nlohmann_json
  PRIVATE_DEPS PkgConfig::HTTPLIB Threads::Threads)
