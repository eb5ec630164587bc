efish_test(dynamics SOURCES test_spatial.cpp test_algorithms.cpp DEPS efish::dynamics efish::validation LABELS unit)
