# What the 2-D and the 3-D BEM share (docs/architecture.md): the boundary conditions and kinds of
# bodies, and the numbering of a system's unknowns (its layout). Header-only.
efish_module(bem_base
  DEPS efish::core)
