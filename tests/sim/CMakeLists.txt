efish_test(sim SOURCES test_scenario.cpp test_cli.cpp test_electric_scene.cpp test_simulator.cpp test_parts.cpp DEPS efish::sim LABELS unit)
target_compile_definitions(test_sim PRIVATE ${EFISH_TEST_DEFS})
add_dependencies(test_sim efish)
