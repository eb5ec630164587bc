efish_test(calibration SOURCES test_calibration.cpp DEPS efish::calibration LABELS unit)
