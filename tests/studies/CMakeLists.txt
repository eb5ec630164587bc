efish_test(studies SOURCES test_eta.cpp test_sweep.cpp test_currents.cpp DEPS efish::studies
  efish::validation LABELS unit)

# `efish sweep` serially, on two threads and under mpirun -n 2; killed and resumed.
add_test(NAME sweep_cli
         COMMAND /usr/bin/python3 -m unittest -v test_sweep_cli
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(sweep_cli PROPERTIES LABELS "integration" TIMEOUT ${EFISH_TIMEOUT_900}
  ENVIRONMENT "EFISH_BIN=$<TARGET_FILE:efish>;EFISH_TIMEOUT_SCALE=${EFISH_TIMEOUT_SCALE}")
