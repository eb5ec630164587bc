efish_test(bem SOURCES test_kernels.cpp test_solver.cpp test_step_solver.cpp DEPS efish::bem LABELS unit)
