# Hierarchical matrices: cluster trees, the admissible block partition, adaptive cross
# approximation with recompression, the parallel product (docs/hmatrix.md).
efish_module(hmatrix
  SOURCES src/cluster.cpp src/hmatrix.cpp
  DEPS efish::core
  PRIVATE_DEPS OpenMP::OpenMP_CXX)
