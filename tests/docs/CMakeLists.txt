# Every Markdown file and section the tree cites exists in the tree (issue 16).
add_test(NAME docs.citations
         COMMAND ${CFSIM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_citations.py ${CMAKE_SOURCE_DIR})
set_tests_properties(docs.citations PROPERTIES TIMEOUT 60 LABELS unit)
# docs/parameters.md is generated from the parameter tables and must stay in sync with them.
add_test(NAME docs.parameters
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_parameters_doc.sh $<TARGET_FILE:cfsim-params>
                 ${CMAKE_SOURCE_DIR}/docs/parameters.md)
set_tests_properties(docs.parameters PROPERTIES TIMEOUT 60 LABELS unit)
