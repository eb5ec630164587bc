efish_test(hydro SOURCES test_fluid.cpp DEPS efish::hydro efish::validation LABELS unit)
