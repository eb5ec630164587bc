# The Python module `efish` (docs/python.md): the compiled part efish._efish (pybind11) and the
# package around it. In the build tree it is importable with PYTHONPATH=<build>/python;
# `cmake --install` puts it in <prefix>/${EFISH_PYTHON_INSTALL_DIR}.
# Debian's python3 (the one the tests and figure scripts run), not another one earlier in PATH.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
endif()
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG REQUIRED)
set(EFISH_PYTHON_INSTALL_DIR "lib/python3/site-packages" CACHE STRING
    "Where cmake --install puts the efish Python package (relative to the prefix)")

pybind11_add_module(efish_python MODULE NO_EXTRAS src/module.cpp)
target_link_libraries(efish_python PRIVATE efish::sim efish::studies efish::validation
                                           efish::calibration)
set_target_properties(efish_python PROPERTIES OUTPUT_NAME _efish
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/efish)
efish_target_defaults(efish_python)
# The package's Python files beside the compiled module, in the build tree.
configure_file(efish/__init__.py ${CMAKE_BINARY_DIR}/python/efish/__init__.py COPYONLY)

install(TARGETS efish_python LIBRARY DESTINATION ${EFISH_PYTHON_INSTALL_DIR}/efish)
install(FILES efish/__init__.py DESTINATION ${EFISH_PYTHON_INSTALL_DIR}/efish)
