# The tree is self-contained: nothing refers to a path outside the checkout.
add_test(NAME tree.self_contained COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_self_contained.sh)
set_tests_properties(tree.self_contained PROPERTIES TIMEOUT 60 LABELS unit
  ENVIRONMENT "CFSIM_SRC=${CMAKE_SOURCE_DIR}")
