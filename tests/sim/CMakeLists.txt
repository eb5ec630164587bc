efish_test(sim SOURCES test_cli.cpp test_electric_scene.cpp test_simulator.cpp test_parts.cpp test_coupled_loop.cpp test_exploration.cpp DEPS efish::sim efish::studies LABELS unit)
target_compile_definitions(test_sim PRIVATE ${EFISH_TEST_DEFS})
add_dependencies(test_sim efish)

# `efish paper --quick` and its report against the reproduction targets of docs/simulator.md (long: label validation).
add_test(NAME paper_report
         COMMAND /usr/bin/python3 -m unittest -v test_paper_report
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(paper_report PROPERTIES LABELS "validation" TIMEOUT ${EFISH_TIMEOUT_1800}
  ENVIRONMENT "EFISH_BIN=$<TARGET_FILE:efish>;EFISH_SOURCE_DIR=${PROJECT_SOURCE_DIR};EFISH_TIMEOUT_SCALE=${EFISH_TIMEOUT_SCALE}")

# `efish paper --study models`: the 3-D drops near A against the 2-D ones (coarse 3-D mesh, 6 s).
add_test(NAME paper_models
         COMMAND /usr/bin/python3 -m unittest -v test_paper_models
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(paper_models PROPERTIES LABELS "validation" TIMEOUT ${EFISH_TIMEOUT_3600}
  ENVIRONMENT "EFISH_BIN=$<TARGET_FILE:efish>;EFISH_SOURCE_DIR=${PROJECT_SOURCE_DIR};EFISH_TIMEOUT_SCALE=${EFISH_TIMEOUT_SCALE}")

# efish run interrupted by SIGINT / SIGTERM, an unwritable --out, a reused --out.
add_test(NAME run_cli
         COMMAND /usr/bin/python3 -m unittest -v test_run_cli
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(run_cli PROPERTIES LABELS "integration" TIMEOUT ${EFISH_TIMEOUT_600}
  ENVIRONMENT "EFISH_BIN=$<TARGET_FILE:efish>;EFISH_SOURCE_DIR=${PROJECT_SOURCE_DIR};EFISH_TIMEOUT_SCALE=${EFISH_TIMEOUT_SCALE}")
