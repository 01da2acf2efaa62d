# Test suite: cmocka unit tests per model part and integration tests with real processes.
set(CFSIM_SHARED_DIR ${CMAKE_SOURCE_DIR}/../shared CACHE PATH "the project's shared references")
foreach(dir runtime model ode log integration validate)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
