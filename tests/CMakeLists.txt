# Test suite: cmocka unit tests per model part and integration tests with real processes.
set(CFSIM_SKIP_TEST_DIRS "" CACHE STRING "test directories to leave out of this build tree")
set(CFSIM_SHARED_DIR ${CMAKE_SOURCE_DIR}/../shared CACHE PATH "the project's shared references")
foreach(dir runtime model ode log integration validate firmware gateway crtp fuzz security sdk client)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt AND NOT dir IN_LIST CFSIM_SKIP_TEST_DIRS)
    add_subdirectory(${dir})
  endif()
endforeach()
