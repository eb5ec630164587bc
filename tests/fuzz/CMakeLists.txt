# Seeded mutation fuzzing of the readers (scenario YAML, lab CSV, protocol JSON, Gmsh MSH, sweep
# plan, calibration file): 1e5 inputs per target by default (EFISH_FUZZ_INPUTS; the sweep plan a
# tenth); label fuzz, in the default suite.
efish_test(fuzz SOURCES test_fuzz.cpp DEPS efish::sim efish::studies efish::calibration efish::net efish::bem3d LABELS fuzz)
target_compile_definitions(test_fuzz PRIVATE ${EFISH_TEST_DEFS})
