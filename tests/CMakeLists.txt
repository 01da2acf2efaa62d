# Test suite: cmocka unit tests per model part and integration tests with real processes.
set(CFSIM_SKIP_TEST_DIRS "" CACHE STRING "test directories to leave out of this build tree")
foreach(dir tree runtime model ode log integration validate firmware gateway crtp fuzz security sdk client launcher docs
    registry)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt AND NOT dir IN_LIST CFSIM_SKIP_TEST_DIRS)
    add_subdirectory(${dir})
  endif()
endforeach()
