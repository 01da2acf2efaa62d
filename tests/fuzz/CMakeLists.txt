# Fuzzing (issue 9). Each harness fuzz_<target>.c defines LLVMFuzzerTestOneInput.
#  - Normal build (any compiler): fuzz_replay_<target> runs the harness on every file of
#    <target>/seeds and <target>/regressions; a ctest (LABELS unit), so ./cfsim test re-checks
#    every seed and every past crash input, also under ASan/UBSan.
#  - clang with -DCFSIM_FUZZ=ON (./cfsim fuzz configures build/fuzz so): the libFuzzer
#    executables fuzz_<target>, with address and undefined-behaviour sanitizers.
set(CFSIM_FUZZ_TARGETS scenario log wire)
set(fuzz_scenario_libs cfsim_registry)
set(fuzz_log_libs cfsim_core)
set(fuzz_wire_libs cfsim_gateway_wire)
# The CRTP decoder is written in parallel on another branch; its harness waits for it.
if(EXISTS ${CMAKE_SOURCE_DIR}/services/crtp/crtp.h)
  list(APPEND CFSIM_FUZZ_TARGETS crtp)
  set(fuzz_crtp_libs cfsim_crtp) # the library services/crtp is expected to define
  set(fuzz_crtp_includes ${CMAKE_SOURCE_DIR}/services/crtp)
endif()

set(CFSIM_FUZZ_ENABLED OFF)
if(CFSIM_FUZZ AND CMAKE_C_COMPILER_ID STREQUAL "Clang")
  set(CFSIM_FUZZ_ENABLED ON)
elseif(CFSIM_FUZZ)
  message(WARNING "CFSIM_FUZZ needs clang (CMAKE_C_COMPILER=clang); building the replays only")
endif()

foreach(target ${CFSIM_FUZZ_TARGETS})
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${target}.c)
  if(CFSIM_FUZZ_ENABLED)
    add_executable(fuzz_${target} ${src})
    target_link_libraries(fuzz_${target} PRIVATE ${fuzz_${target}_libs})
    target_include_directories(fuzz_${target} PRIVATE ${fuzz_${target}_includes})
    target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_replay_${target} ${src} fuzz_replay.c)
    target_link_libraries(fuzz_replay_${target} PRIVATE ${fuzz_${target}_libs})
    target_include_directories(fuzz_replay_${target} PRIVATE ${fuzz_${target}_includes})
    add_test(NAME fuzz.replay_${target}
             COMMAND fuzz_replay_${target} ${CMAKE_CURRENT_SOURCE_DIR}/${target}/seeds
                     ${CMAKE_CURRENT_SOURCE_DIR}/${target}/regressions)
    set_tests_properties(fuzz.replay_${target} PROPERTIES TIMEOUT 120 LABELS unit)
  endif()
endforeach()

# The wire seeds' generator (run by hand: fuzz_wire_seeds tests/fuzz/wire/seeds).
add_executable(fuzz_wire_seeds gen_wire_seeds.c)
target_link_libraries(fuzz_wire_seeds PRIVATE cfsim_gateway_wire)
