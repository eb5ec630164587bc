# The electric layer: scene + robot -> boundary meshes, the ElectricModel interface and its 2-D
# BEM implementation, the free-space correction table.
efish_module(electric
  SOURCES src/meshing.cpp src/bem2d_model.cpp src/bem3d_model.cpp src/free_space.cpp
          src/robot3d.cpp src/robot3d_bent.cpp src/mesh_body.cpp
  DEPS efish::bem efish::bem3d efish::model efish::control
  PRIVATE_DEPS OpenMP::OpenMP_CXX)
