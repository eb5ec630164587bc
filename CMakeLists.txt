cmake_minimum_required(VERSION 3.25)
project(efish VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Multi-physics simulator of an electric fish-like robot")

option(EFISH_BUILD_TESTS "Build the GoogleTest suites" ON)
option(EFISH_BUILD_BENCH "Build the Google Benchmark programs" OFF)
option(EFISH_SANITIZE "Build with AddressSanitizer and UBSan" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # the static libraries also go into the Python module

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(EfishSuiteSparse REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED)
find_package(TBB REQUIRED)  # the 2-D assembly rows (lib/bem/src/rows.h)
find_package(cppzmq 4.7 REQUIRED)
find_package(MPI 3.0 REQUIRED COMPONENTS CXX)  # efish sweep under mpirun (docs/sweep.md)

include(EfishTargets)

add_subdirectory(lib/core)
add_subdirectory(lib/bem_base)
add_subdirectory(lib/bem)
add_subdirectory(lib/hmatrix)
add_subdirectory(lib/bem3d)
add_subdirectory(lib/dynamics)
add_subdirectory(lib/hydro)
add_subdirectory(lib/control)
add_subdirectory(lib/config)
add_subdirectory(lib/model)
add_subdirectory(lib/contact)
add_subdirectory(lib/electric)
add_subdirectory(lib/scenario)
add_subdirectory(lib/sim)
add_subdirectory(lib/net)
add_subdirectory(lib/studies)
add_subdirectory(lib/viewer)
add_subdirectory(validation)
add_subdirectory(calibration)
add_subdirectory(apps/efish)
add_subdirectory(python)

# The installable package: headers, libraries and the efish tool under the prefix, the figure
# scripts and the paper's scenarios under share/efish, and efishConfig.cmake for
# find_package(efish) (docs/architecture.md).
include(CMakePackageConfigHelpers)
set(EFISH_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/efish)
install(EXPORT efishTargets NAMESPACE efish:: DESTINATION ${EFISH_CMAKE_DIR})
configure_package_config_file(cmake/efishConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/efishConfig.cmake
                              INSTALL_DESTINATION ${EFISH_CMAKE_DIR}
                              PATH_VARS CMAKE_INSTALL_BINDIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/efishConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/efishConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/efishConfigVersion.cmake
        DESTINATION ${EFISH_CMAKE_DIR})
install(DIRECTORY paper/ DESTINATION ${CMAKE_INSTALL_DATADIR}/efish/paper)
install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/efish/scenarios)

if(EFISH_BUILD_TESTS)
  enable_testing()
  find_package(GTest 1.12 REQUIRED)
  add_subdirectory(tests)
endif()
if(EFISH_BUILD_BENCH)
  find_package(benchmark 1.7 REQUIRED)
  add_subdirectory(bench)
endif()
