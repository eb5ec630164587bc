efish_test(studies SOURCES test_eta.cpp DEPS efish::studies LABELS unit)
