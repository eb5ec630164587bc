efish_test(electric SOURCES test_bem2d_model.cpp test_bem3d_model.cpp test_robot3d_bent.cpp DEPS efish::electric efish::validation OpenMP::OpenMP_CXX LABELS unit)
efish_test(electric_swim SOURCES test_bem3d_swim.cpp DEPS efish::electric LABELS validation)
