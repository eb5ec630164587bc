# Helpers shared by every efish target: language level, warnings, sanitizers, installation.
include(GNUInstallDirs)
# -Wno-restrict: GCC 12 false positive on std::string concatenation (GCC bug 105329).
# No fused multiply-add contraction: the AVX-512 clones of the vector loops (target_clones) would
# otherwise round differently from their AVX2 and baseline builds (docs/bem.md, "Element tables").
set(EFISH_FP -ffp-contract=off)
set(EFISH_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wno-restrict)

function(efish_target_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF)
  target_compile_options(${target} PRIVATE ${EFISH_WARNINGS} ${EFISH_FP})
  if(EFISH_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-sanitize-recover=undefined
                           -fno-omit-frame-pointer)
    target_link_options(${target} PUBLIC -fsanitize=address,undefined)
    # Under ASan Eigen stops trusting malloc's 16-byte alignment and frees through its own
    # offset header, but Debian's static Ceres (not sanitized) instantiates the same inline
    # Eigen functions with plain malloc/free; when the linker keeps Ceres's copy of one, a
    # matrix allocated one way is freed the other (a heap-buffer-overflow in
    # handmade_aligned_free). One convention for the whole binary: plain malloc, as in release
    # (glibc's and ASan's malloc align to 16 on x86-64; Eigen asserts it in this build).
    target_compile_definitions(${target} PRIVATE EIGEN_MALLOC_ALREADY_ALIGNED=1)
  endif()
endfunction()

# efish_module(NAME SOURCES... DEPS ...): library efish_<name>, alias efish::<name>,
# public headers in include/, private sources in src/.
function(efish_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  if(ARG_SOURCES)
    add_library(efish_${name} ${ARG_SOURCES})
    target_include_directories(efish_${name}
                               PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                               PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
    target_link_libraries(efish_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
    efish_target_defaults(efish_${name})
  else()
    add_library(efish_${name} INTERFACE)
    target_include_directories(efish_${name}
                               INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(efish_${name} INTERFACE ${ARG_DEPS})
    target_compile_features(efish_${name} INTERFACE cxx_std_20)
  endif()
  add_library(efish::${name} ALIAS efish_${name})
  # Installed as efish::<name> (find_package(efish)): the library, and its public headers.
  set_target_properties(efish_${name} PROPERTIES EXPORT_NAME ${name})
  install(TARGETS efish_${name} EXPORT efishTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

# efish_test(MODULE SOURCES... LABELS ...): one GoogleTest executable per module.
function(efish_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(test_${name} ${ARG_SOURCES})
  target_link_libraries(test_${name} PRIVATE ${ARG_DEPS} efish_testing GTest::gtest GTest::gtest_main)
  efish_target_defaults(test_${name})
  gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS "${ARG_LABELS}")
endfunction()
