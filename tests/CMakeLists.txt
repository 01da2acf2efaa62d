# Test suite: cmocka unit tests per model part and integration tests with real processes.

# cfsim_unit_tests(PREFIX TIMEOUT_S ENTRY...): a cmocka test per ENTRY "name:library[:library...]",
# the program built from name.c and linked with the libraries, the test PREFIX.name (label unit).
function(cfsim_unit_tests prefix timeout_s)
  foreach(entry ${ARGN})
    string(REPLACE ":" ";" parts ${entry})
    list(GET parts 0 name)
    list(SUBLIST parts 1 -1 libraries)
    add_executable(${name} ${name}.c)
    target_link_libraries(${name} PRIVATE ${libraries} PkgConfig::CMOCKA m)
    add_test(NAME ${prefix}.${name} COMMAND ${name})
    set_tests_properties(${prefix}.${name} PROPERTIES TIMEOUT ${timeout_s} LABELS unit)
  endforeach()
endfunction()

set(CFSIM_SKIP_TEST_DIRS "" CACHE STRING "test directories to leave out of this build tree")
foreach(dir tree runtime model ode log integration validate firmware gateway crtp fuzz security sdk client launcher docs mocap
    registry)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt AND NOT dir IN_LIST CFSIM_SKIP_TEST_DIRS)
    add_subdirectory(${dir})
  endif()
endforeach()
