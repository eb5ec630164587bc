efish_module(bem
  SOURCES src/kernels.cpp src/mesh.cpp src/solver.cpp src/quadratic.cpp src/step_solver.cpp src/fast_step.cpp
          src/gemv.cpp
          src/threads.cpp
  DEPS efish::core OpenMP::OpenMP_CXX
  PRIVATE_DEPS TBB::tbb)
