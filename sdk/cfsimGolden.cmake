# cfsim_add_golden_test: a ctest that runs a cfsim scenario with the user's participant in place
# of a built-in one and checks the run's log against a golden log.
#
#   cfsim_add_golden_test(NAME lemniscate_golden
#     SCENARIO paper/lemniscate           # built-in name, or a YAML file (relative: to this dir)
#     PARTICIPANT my-controller           # an executable target, or a path to an executable
#     ROLE controller                     # the role it replaces (run.replace.<role>)
#     GOLDEN golden/lemniscate.cbor       # the golden log (relative: to this dir)
#     [SET key=value ...]                 # scenario overrides (--set)
#     [TOLERANCE key=abs ...]             # cfsim-check tolerances (topic.field=abs or field=abs)
#     [TIMEOUT seconds])                  # default 300
#
# The run uses the installed cfsim-launch, time-master and services; its directory is
# <build>/cfsim-golden/<NAME>/run. With CFSIM_UPDATE_GOLDEN=1 in the environment the test
# writes the run's log as the golden log instead of checking it (to create or refresh it).
set(_CFSIM_GOLDEN_SCRIPT "${CMAKE_CURRENT_LIST_DIR}/cfsim_golden_run.cmake")

function(cfsim_add_golden_test)
  cmake_parse_arguments(G "" "NAME;SCENARIO;PARTICIPANT;ROLE;GOLDEN;TIMEOUT" "SET;TOLERANCE"
                        ${ARGN})
  foreach(arg NAME SCENARIO PARTICIPANT ROLE GOLDEN)
    if(NOT G_${arg})
      message(FATAL_ERROR "cfsim_add_golden_test: ${arg} is required")
    endif()
  endforeach()
  if(G_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "cfsim_add_golden_test(${G_NAME}): unknown arguments ${G_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT G_TIMEOUT)
    set(G_TIMEOUT 300)
  endif()
  if(TARGET ${G_PARTICIPANT})
    set(participant "$<TARGET_FILE:${G_PARTICIPANT}>")
  else()
    get_filename_component(participant "${G_PARTICIPANT}" ABSOLUTE)
  endif()
  set(scenario "${G_SCENARIO}")
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${G_SCENARIO}")
    set(scenario "${CMAKE_CURRENT_SOURCE_DIR}/${G_SCENARIO}")
  endif()
  get_filename_component(golden "${G_GOLDEN}" ABSOLUTE)
  # lists travel to the script '|'-separated (a ';' would split the -D argument)
  string(REPLACE ";" "|" sets "${G_SET}")
  string(REPLACE ";" "|" tolerances "${G_TOLERANCE}")
  add_test(NAME ${G_NAME}
    COMMAND ${CMAKE_COMMAND}
      "-DCFSIM_LAUNCH=$<TARGET_FILE:cfsim::launch>" "-DCFSIM_CHECK=$<TARGET_FILE:cfsim::check>"
      "-DSCENARIO=${scenario}" "-DPARTICIPANT=${participant}" "-DROLE=${G_ROLE}"
      "-DGOLDEN=${golden}" "-DWORK=${CMAKE_CURRENT_BINARY_DIR}/cfsim-golden/${G_NAME}"
      "-DSETS=${sets}" "-DTOLERANCES=${tolerances}"
      -P "${_CFSIM_GOLDEN_SCRIPT}")
  set_tests_properties(${G_NAME} PROPERTIES TIMEOUT ${G_TIMEOUT} LABELS cfsim-golden)
endfunction()
