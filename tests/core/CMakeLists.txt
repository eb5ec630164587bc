efish_test(core SOURCES test_polyline.cpp test_io.cpp test_convergence.cpp
           DEPS efish::core LABELS unit)
