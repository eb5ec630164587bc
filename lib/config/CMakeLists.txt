# The file-format layer: YAML schemas of options structs (read with validation, write resolved).
efish_module(config
  SOURCES src/schema.cpp
  DEPS efish::core yaml-cpp)
