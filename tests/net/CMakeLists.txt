efish_test(net SOURCES test_protocol.cpp DEPS efish::net LABELS unit)

# The services as separate processes on loopback (lockstep vs efish run, the Python controller,
# commands, faults, signals, real-time pacing): one ctest per test method of test_services.py
# (read from the file), so that each has its own timeout and ctest spreads them over the cores.
# Each test uses its own ports.
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/test_services.py efish_service_tests
     REGEX "^    def test_[a-z0-9_]+\\(self\\):")
foreach(line IN LISTS efish_service_tests)
  string(REGEX REPLACE "^    def (test_[a-z0-9_]+)\\(self\\):.*" "\\1" name "${line}")
  add_test(NAME net_services.${name}
           COMMAND /usr/bin/python3 -m unittest -v test_services.NetworkedRun.${name}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(net_services.${name} PROPERTIES LABELS "integration" TIMEOUT ${EFISH_TIMEOUT_600}
    ENVIRONMENT "EFISH_BIN=$<TARGET_FILE:efish>;EFISH_SOURCE_DIR=${PROJECT_SOURCE_DIR};EFISH_TIMEOUT_SCALE=${EFISH_TIMEOUT_SCALE}")
endforeach()
list(LENGTH efish_service_tests efish_service_count)
if(efish_service_count LESS 10)
  message(FATAL_ERROR "tests/net: found only ${efish_service_count} tests in test_services.py")
endif()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_services.py)
