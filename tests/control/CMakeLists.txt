efish_test(control SOURCES test_cpg.cpp test_sensing.cpp test_sensorimotor.cpp DEPS efish::control efish::sim LABELS unit)
