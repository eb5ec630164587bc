efish_test(net SOURCES test_protocol.cpp DEPS efish::net LABELS unit)

# The services as separate processes on loopback (lockstep vs efish run, the Python controller,
# commands, faults, signals, real-time pacing).
add_test(NAME net_services
         COMMAND /usr/bin/python3 -m unittest -v test_services
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(net_services PROPERTIES LABELS "integration" TIMEOUT ${EFISH_TIMEOUT_600}
  ENVIRONMENT "EFISH_BIN=$<TARGET_FILE:efish>;EFISH_SOURCE_DIR=${PROJECT_SOURCE_DIR};EFISH_TIMEOUT_SCALE=${EFISH_TIMEOUT_SCALE}")
