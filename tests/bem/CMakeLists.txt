efish_test(bem SOURCES test_kernels.cpp test_solver.cpp test_step_solver.cpp test_gemv.cpp test_kernel_log.cpp
           DEPS efish::bem
           LABELS unit)
# The fast step's internal rows (lib/bem/src/element_table.h) are checked against KernelRow.
target_include_directories(test_bem PRIVATE ${PROJECT_SOURCE_DIR}/lib/bem/src)
