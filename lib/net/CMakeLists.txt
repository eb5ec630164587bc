efish_module(net
  SOURCES src/protocol.cpp src/services.cpp
  DEPS efish::sim nlohmann_json::nlohmann_json
  PRIVATE_DEPS cppzmq)
