# Tests of the Kooi ODE model, the single-process ODE validation loop, and the paper tools.
add_executable(test_kooi_ode test_kooi_ode.c)
target_link_libraries(test_kooi_ode PRIVATE cfsim_odemodel_model PkgConfig::CMOCKA m)
add_test(NAME ode_kooi_model COMMAND test_kooi_ode)

add_executable(test_ode_loop test_ode_loop.c)
target_link_libraries(test_ode_loop PRIVATE cfsim_odemodel_model cfsim_trajectory_model cfsim_tools
                                            PkgConfig::CMOCKA m)
target_compile_definitions(test_ode_loop PRIVATE CFSIM_REFERENCE_DIR="${CFSIM_REFERENCE_DIR}")
add_test(NAME ode_loop_line_reference COMMAND test_ode_loop)

add_executable(test_paper_stats test_paper_stats.c)
target_link_libraries(test_paper_stats PRIVATE cfsim_tools PkgConfig::CMOCKA m)
target_compile_definitions(test_paper_stats PRIVATE CFSIM_REFERENCE_DIR="${CFSIM_REFERENCE_DIR}")
add_test(NAME ode_paper_stats COMMAND test_paper_stats)

add_executable(test_paper_plot test_paper_plot.c)
target_link_libraries(test_paper_plot PRIVATE cfsim_tools PkgConfig::CMOCKA)
target_compile_definitions(test_paper_plot PRIVATE CFSIM_PLOTREF="$<TARGET_FILE:cfsim-plotref>"
                                                   CFSIM_REFERENCE_DIR="${CFSIM_REFERENCE_DIR}")
add_dependencies(test_paper_plot cfsim-plotref)
add_test(NAME ode_paper_plot COMMAND test_paper_plot)

set_tests_properties(ode_kooi_model ode_loop_line_reference ode_paper_stats ode_paper_plot
                     PROPERTIES TIMEOUT 120 LABELS unit)
