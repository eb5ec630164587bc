# The networked framework: the message protocol, the shared ZeroMQ plumbing, the request loop of
# the electric and sensorimotor services, the swimming service's peers and its coupled loop.
efish_module(net
  SOURCES src/protocol.cpp src/transport.cpp src/server.cpp src/peer.cpp src/part_services.cpp
          src/swim_service.cpp
  DEPS efish::sim nlohmann_json::nlohmann_json
  PRIVATE_DEPS cppzmq)
