add_executable(efish main.cpp cmd_run.cpp)
target_link_libraries(efish PRIVATE efish::sim CLI11::CLI11)
efish_target_defaults(efish)
