efish_test(electric SOURCES test_bem2d_model.cpp test_bem3d_model.cpp DEPS efish::electric efish::validation OpenMP::OpenMP_CXX LABELS unit)
