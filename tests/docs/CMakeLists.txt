# Every Markdown file and section the tree cites exists in the tree (issue 16).
add_test(NAME docs.citations
         COMMAND ${CFSIM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_citations.py ${CMAKE_SOURCE_DIR})
set_tests_properties(docs.citations PROPERTIES TIMEOUT 60 LABELS unit)
