# CBOR run log: writer/reader round trip, truncation and corruption, and the paper CSV export.
foreach(t test_cfs_log test_cfs_export)
  add_executable(${t} ${t}.c)
  target_link_libraries(${t} PRIVATE cfsim_core PkgConfig::CMOCKA)
  add_test(NAME ${t} COMMAND ${t})
  set_tests_properties(${t} PROPERTIES TIMEOUT 60 LABELS unit)
endforeach()
