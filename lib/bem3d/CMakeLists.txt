# The 3-D Laplace BEM: triangle surface meshes, closed-form layer potentials, the dense solver
# with the 2-D boundary kinds, mesh generators (docs/bem3d.md).
efish_module(bem3d
  SOURCES src/mesh.cpp src/kernels.cpp src/solver.cpp src/step_solver.cpp src/compressed.cpp src/compressed_parts.cpp src/compressed_step.cpp
          src/meshes.cpp
          src/gmsh.cpp
  DEPS efish::bem_base efish::hmatrix efish::core
  PRIVATE_DEPS OpenMP::OpenMP_CXX)
