# Finds SuiteSparse (CHOLMOD, UMFPACK, AMD, COLAMD, SuiteSparse_config): Debian ships no CMake
# config for SuiteSparse 5.x. Defines EfishSuiteSparse_FOUND and the imported target
# efish_suitesparse::suitesparse.
find_path(EfishSuiteSparse_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
set(_efish_ss_libs)
foreach(_c cholmod umfpack amd colamd camd ccolamd suitesparseconfig)
  find_library(EfishSuiteSparse_${_c}_LIBRARY NAMES ${_c})
  list(APPEND _efish_ss_libs EfishSuiteSparse_${_c}_LIBRARY)
endforeach()
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(EfishSuiteSparse REQUIRED_VARS EfishSuiteSparse_INCLUDE_DIR ${_efish_ss_libs})
if(EfishSuiteSparse_FOUND AND NOT TARGET efish_suitesparse::suitesparse)
  add_library(efish_suitesparse::suitesparse INTERFACE IMPORTED)
  set(_efish_ss_paths)
  foreach(_v ${_efish_ss_libs})
    list(APPEND _efish_ss_paths ${${_v}})
  endforeach()
  set_target_properties(efish_suitesparse::suitesparse PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${EfishSuiteSparse_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${_efish_ss_paths}")
endif()
mark_as_advanced(EfishSuiteSparse_INCLUDE_DIR ${_efish_ss_libs})
