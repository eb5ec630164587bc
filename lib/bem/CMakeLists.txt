efish_module(bem
  SOURCES src/kernels.cpp src/mesh.cpp src/solver.cpp src/quadratic.cpp src/step_solver.cpp src/fast_step.cpp src/fast_centres.cpp
          src/fast_expansions.cpp src/robot_reuse.cpp
          src/added_mass.cpp
          src/gemv.cpp src/dense.cpp src/dense_avx2.cpp
          src/rows.cpp
  DEPS efish::bem_base efish::core OpenMP::OpenMP_CXX
  PRIVATE_DEPS TBB::tbb)
# dense_avx2.cpp: Eigen renamed and built for AVX2 + FMA, chosen at run time (src/dense.h).
set_source_files_properties(src/dense_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma"
                            COMPILE_DEFINITIONS EIGEN_DONT_PARALLELIZE)
