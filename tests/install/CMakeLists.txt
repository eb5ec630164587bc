# The installed package used by a separate project (examples/cpp) through find_package(efish).
add_test(NAME install_consumer
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install_consumer PROPERTIES LABELS "example" TIMEOUT ${EFISH_TIMEOUT_900}
  ENVIRONMENT "EFISH_PYTHON_PRELOAD=${EFISH_PYTHON_PRELOAD}")
