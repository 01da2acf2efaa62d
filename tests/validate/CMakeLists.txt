# The paper validation: run_compare on synthetic logs (unit), and cfsim-validate / cfsim-compare
# on real distributed runs against the paper's Tables III-VII (integration).
add_executable(test_run_compare test_run_compare.c)
target_link_libraries(test_run_compare PRIVATE cfsim_run_compare PkgConfig::CMOCKA)
add_test(NAME validate.run_compare COMMAND test_run_compare)
set_tests_properties(validate.run_compare PROPERTIES TIMEOUT 60 LABELS unit)

function(cfsim_validate_test name script)
  add_test(NAME ${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script})
  # 9 runs take ~10-20 s on 2 cores; generous for a loaded machine
  set_tests_properties(${name} PROPERTIES TIMEOUT 600 LABELS integration
    ENVIRONMENT "CFSIM_BIN=${CFSIM_BIN_DIR};CFSIM_SRC=${CMAKE_SOURCE_DIR};CFSIM_REFERENCE=${CFSIM_REFERENCE_DIR}")
endfunction()
cfsim_validate_test(validate.paper_tables test_paper_tables.sh)
cfsim_validate_test(validate.failures test_failures.sh)
# ./cfsim compare --profiles: paper-2022 vs cf2-firmware on the four paper trajectories (fused).
cfsim_validate_test(validate.compare_profiles test_compare_profiles.sh)
