efish_test(dynamics SOURCES test_spatial.cpp test_algorithms.cpp DEPS efish::dynamics efish::validation LABELS unit)
efish_test(dynamics_allocation SOURCES test_allocation.cpp DEPS efish::sim LABELS unit)
