# Calibration of eta (and sensor parameters) against measured currents, with Ceres.
efish_module(calibration
  SOURCES src/lab_data.cpp src/fit.cpp
  DEPS efish::electric efish::config Ceres::ceres)
