add_executable(efish main.cpp cmd_run.cpp cmd_convergence.cpp cmd_currents.cpp cmd_eta.cpp cmd_validate.cpp cmd_table.cpp cmd_calibrate.cpp cmd_paper.cpp cmd_serve.cpp cmd_sweep.cpp
                     mpi_sweep.cpp plots.cpp)
target_link_libraries(efish PRIVATE efish::sim efish::studies efish::validation efish::calibration efish::net CLI11::CLI11 OpenMP::OpenMP_CXX
                                    MPI::MPI_CXX)
target_compile_definitions(efish PRIVATE EFISH_PLOTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/plots"
                                        EFISH_PAPER_DIR="${PROJECT_SOURCE_DIR}/paper")
efish_target_defaults(efish)
install(TARGETS efish RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY plots/ DESTINATION ${CMAKE_INSTALL_DATADIR}/efish/plots)
