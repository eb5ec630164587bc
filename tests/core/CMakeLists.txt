efish_test(core SOURCES test_polyline.cpp test_io.cpp test_convergence.cpp test_statistics.cpp
           DEPS efish::core LABELS unit)
