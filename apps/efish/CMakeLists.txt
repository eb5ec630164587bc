set(EFISH_VIEWER_BUILD_DIR ${CMAKE_BINARY_DIR}/share/efish/viewer)  # the viewer's page, below
add_executable(efish main.cpp cmd_run.cpp cmd_convergence.cpp cmd_currents.cpp cmd_eta.cpp cmd_validate.cpp cmd_table.cpp cmd_calibrate.cpp cmd_paper.cpp cmd_serve.cpp cmd_sweep.cpp
                     mpi_sweep.cpp plots.cpp cmd_view.cpp)
target_link_libraries(efish PRIVATE efish::sim efish::studies efish::viewer efish::validation efish::calibration efish::net CLI11::CLI11 OpenMP::OpenMP_CXX
                                    MPI::MPI_CXX)
target_compile_definitions(efish PRIVATE EFISH_PLOTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/plots"
                                        EFISH_PAPER_DIR="${PROJECT_SOURCE_DIR}/paper"
                                        EFISH_VIEWER_DIR="${EFISH_VIEWER_BUILD_DIR}")
efish_target_defaults(efish)

# The viewer's page (docs/viewer.md): its own files and the npm libraries it loads (installed into
# viewer/node_modules by scripts/install-deps.sh), laid out under share/efish/viewer beside the
# build's bin/ as the installed package lays them out beside its bin/. Copied at configure time
# (configure_file re-runs when a source changes); no file is fetched at run time.
set(viewer_src ${CMAKE_CURRENT_SOURCE_DIR}/viewer)
set(viewer_npm ${viewer_src}/node_modules)
set(viewer_files
    "index.html=${viewer_src}/index.html" "viewer.js=${viewer_src}/viewer.js"
    "viewer.css=${viewer_src}/viewer.css"
    "vendor/three/three.module.js=${viewer_npm}/three/build/three.module.js"
    "vendor/three/three.core.js=${viewer_npm}/three/build/three.core.js"
    "vendor/three/addons/controls/OrbitControls.js=${viewer_npm}/three/examples/jsm/controls/OrbitControls.js"
    "vendor/uplot/uPlot.iife.min.js=${viewer_npm}/uplot/dist/uPlot.iife.min.js"
    "vendor/uplot/uPlot.min.css=${viewer_npm}/uplot/dist/uPlot.min.css")
set(EFISH_VIEWER_COMPLETE ON)
foreach(entry ${viewer_files})
  string(REPLACE "=" ";" pair "${entry}")
  list(GET pair 0 dest)
  list(GET pair 1 src)
  if(EXISTS ${src})
    configure_file(${src} ${EFISH_VIEWER_BUILD_DIR}/${dest} COPYONLY)
  else()
    set(EFISH_VIEWER_COMPLETE OFF)
    message(WARNING "efish view: ${src} missing (run scripts/install-deps.sh): the viewer will "
                    "say so when started")
  endif()
endforeach()
set(EFISH_VIEWER_COMPLETE ${EFISH_VIEWER_COMPLETE} PARENT_SCOPE)
set(EFISH_VIEWER_BUILD_DIR ${EFISH_VIEWER_BUILD_DIR} PARENT_SCOPE)
install(TARGETS efish RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY plots/ DESTINATION ${CMAKE_INSTALL_DATADIR}/efish/plots)
install(DIRECTORY ${EFISH_VIEWER_BUILD_DIR}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/efish/viewer)
