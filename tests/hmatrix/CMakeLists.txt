efish_test(hmatrix SOURCES test_hmatrix.cpp DEPS efish::hmatrix OpenMP::OpenMP_CXX LABELS unit)
