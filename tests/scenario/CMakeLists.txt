efish_test(scenario SOURCES test_scenario.cpp DEPS efish::scenario LABELS unit)
target_compile_definitions(test_scenario PRIVATE ${EFISH_TEST_DEFS})
