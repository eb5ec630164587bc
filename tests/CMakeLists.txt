include(GoogleTest)
add_library(efish_testing INTERFACE)
target_include_directories(efish_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/testing)
target_link_libraries(efish_testing INTERFACE Eigen3::Eigen GTest::gtest)

# Where tests find the built efish tool and the source tree's data files.
set(EFISH_TEST_DEFS EFISH_BIN="$<TARGET_FILE:efish>" EFISH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_subdirectory(core)
add_subdirectory(sim)
add_subdirectory(bem)
add_subdirectory(validation)
add_subdirectory(dynamics)
add_subdirectory(hydro)
add_subdirectory(control)
add_subdirectory(calibration)
add_subdirectory(net)
add_subdirectory(install)
