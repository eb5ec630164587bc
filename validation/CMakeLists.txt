# Verification studies as a library: the efish tool writes their reports, ctest asserts them.
efish_module(validation
  SOURCES src/bem_convergence.cpp src/bem3d_convergence.cpp src/robot_mms.cpp src/dynamics_checks.cpp
          src/hydro_checks.cpp src/convergence_report.cpp src/verdict.cpp
          src/production_mesh.cpp
  DEPS efish::bem efish::bem3d efish::model efish::electric)
