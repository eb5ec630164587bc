efish_test(bem3d SOURCES test_kernels.cpp test_solver.cpp test_gmsh.cpp test_compressed.cpp DEPS efish::bem3d LABELS unit)
