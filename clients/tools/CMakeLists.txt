# Analysis tools: the paper's error statistics and Fig. 3 style plots (no DDS).
# fontconfig comes with cairo; it is linked only to free its caches at exit.
pkg_check_modules(FONTCONFIG REQUIRED IMPORTED_TARGET fontconfig)
add_library(cfsim_tools STATIC paper_stats.c paper_plot.c)
target_include_directories(cfsim_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cfsim_tools PUBLIC PkgConfig::CAIRO PkgConfig::FONTCONFIG m)

# cfsim-plotref: developer tool, renders the plots of a reference CSV.
add_executable(cfsim-plotref cfsim_plotref.c)
target_link_libraries(cfsim-plotref PRIVATE cfsim_tools)
target_compile_definitions(cfsim-plotref PRIVATE
  CFSIM_PLOTREF_DEFAULT_CSV="${CFSIM_REFERENCE_DIR}/reference-line-paper2022.csv")

# Log readers: the text dump (tests, debugging) and the paper-layout CSV export.
add_executable(cfsim-logdump cfsim_logdump.c)
target_link_libraries(cfsim-logdump PRIVATE cfsim_core)
add_executable(cfsim-export cfsim_export.c)
target_link_libraries(cfsim-export PRIVATE cfsim_core)

# The paper's tables between two runs (cfsim-compare) and the whole validation (cfsim-validate,
# which runs cfsim-launch from its own directory).
add_library(cfsim_run_compare STATIC run_compare.c)
target_include_directories(cfsim_run_compare PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cfsim_run_compare PUBLIC cfsim_core cfsim_tools)
add_executable(cfsim-compare cfsim_compare.c)
target_link_libraries(cfsim-compare PRIVATE cfsim_run_compare)
add_executable(cfsim-validate cfsim_validate.c validate_runner.c)
target_link_libraries(cfsim-validate PRIVATE cfsim_run_compare)
target_compile_definitions(cfsim-validate PRIVATE
  CFSIM_PAPER_TABLES_CSV="${CFSIM_REFERENCE_DIR}/paper-tables.csv")

# Golden-log check for CI (`./cfsim check RUN --against GOLDEN`): exact or within tolerances.
add_executable(cfsim-check cfsim_check.c)
target_link_libraries(cfsim-check PRIVATE cfsim_core cfsim_registry m)

# `./cfsim compare --profiles`: the paper trajectories with both profiles (cfsim-launch --fused,
# run from its own directory), their errors, CSVs and plots.
add_executable(cfsim-compare-profiles cfsim_compare_profiles.c validate_runner.c)
target_link_libraries(cfsim-compare-profiles PRIVATE cfsim_run_compare)
