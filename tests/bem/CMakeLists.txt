efish_test(bem SOURCES test_kernels.cpp test_solver.cpp DEPS efish::bem LABELS unit)
