# Seeded mutation fuzzing of the readers (scenario YAML, lab CSV, protocol JSON): 1e5 inputs per
# target by default (EFISH_FUZZ_INPUTS); label fuzz, in the default suite.
efish_test(fuzz SOURCES test_fuzz.cpp DEPS efish::sim efish::calibration efish::net LABELS fuzz)
target_compile_definitions(test_fuzz PRIVATE ${EFISH_TEST_DEFS})
