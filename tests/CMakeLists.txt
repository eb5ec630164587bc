include(GoogleTest)
add_library(efish_testing INTERFACE)
target_include_directories(efish_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/testing)
target_link_libraries(efish_testing INTERFACE Eigen3::Eigen GTest::gtest)

# Timeouts of the long process-level tests: a bound that turns a hang into a failure. Under the
# sanitizers (dev preset) everything runs several times slower, so the bounds scale (the Python
# tests read the same factor from EFISH_TIMEOUT_SCALE).
if(EFISH_SANITIZE)
  set(EFISH_TIMEOUT_SCALE 5)
else()
  set(EFISH_TIMEOUT_SCALE 1)
endif()
foreach(t 600 900 1800 3600)
  math(EXPR EFISH_TIMEOUT_${t} "${t} * ${EFISH_TIMEOUT_SCALE}")
endforeach()

# Where tests find the built efish tool and the source tree's data files.
set(EFISH_TEST_DEFS EFISH_BIN="$<TARGET_FILE:efish>" EFISH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Under the sanitizers (dev preset) the Python interpreter is not instrumented: the module's
# runtime must be loaded first, and the interpreter's own allocations are not ours to report.
set(EFISH_PYTHON_SANITIZER_ENV "")
set(EFISH_PYTHON_PRELOAD "")
if(EFISH_SANITIZE)
  foreach(lib libasan.so libubsan.so)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=${lib}
                    OUTPUT_VARIABLE path OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND preload ${path})
  endforeach()
  string(REPLACE ";" ":" preload "${preload}")
  set(EFISH_PYTHON_PRELOAD "${preload}")  # for a script that starts the interpreter itself
  set(EFISH_PYTHON_SANITIZER_ENV ";LD_PRELOAD=${preload};ASAN_OPTIONS=detect_leaks=0")
endif()

add_subdirectory(core)
add_subdirectory(scenario)
add_subdirectory(sim)
add_subdirectory(bem)
add_subdirectory(hmatrix)
add_subdirectory(bem3d)
add_subdirectory(model)
add_subdirectory(contact)
add_subdirectory(electric)
add_subdirectory(validation)
add_subdirectory(dynamics)
add_subdirectory(hydro)
add_subdirectory(control)
add_subdirectory(calibration)
add_subdirectory(studies)
add_subdirectory(net)
add_subdirectory(fuzz)
add_subdirectory(install)
add_subdirectory(viewer)

# The Python module against the efish tool; the quickstart script without a display.
add_test(NAME python_bindings
         COMMAND /usr/bin/python3 -m unittest -v test_bindings
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
add_test(NAME python_quickstart
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/examples/notebook_quickstart.py
                 --out ${CMAKE_BINARY_DIR}/python_quickstart)
set_tests_properties(python_bindings python_quickstart PROPERTIES LABELS "python" TIMEOUT ${EFISH_TIMEOUT_900}
  ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;MPLBACKEND=Agg;EFISH_BIN=$<TARGET_FILE:efish>;EFISH_SOURCE_DIR=${PROJECT_SOURCE_DIR};EFISH_TIMEOUT_SCALE=${EFISH_TIMEOUT_SCALE}${EFISH_PYTHON_SANITIZER_ENV}")
