# Example programs built against an installed efish (cmake --install build --prefix P, then
# cmake -S examples/cpp -B B -DCMAKE_PREFIX_PATH=P). ctest builds and runs them (label example).
cmake_minimum_required(VERSION 3.25)
project(efish_examples LANGUAGES CXX)

find_package(efish 0.1 REQUIRED)

add_executable(currents currents.cpp)
target_link_libraries(currents PRIVATE efish::electric)

add_executable(swim swim.cpp)
target_link_libraries(swim PRIVATE efish::model efish::control)

add_executable(run_scenario run_scenario.cpp)
target_link_libraries(run_scenario PRIVATE efish::sim)
