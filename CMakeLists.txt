cmake_minimum_required(VERSION 3.20)
project(cfsim VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
# libcfsim-client is a shared library (Python loads it) built from the static libraries
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(CFSIM_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(CFSIM_TESTS "Build the test suite" ON)

# snprintf into fixed buffers truncates by design; the warning would flag every one of them.
add_compile_options(-Wall -Wextra -Werror -Wno-format-truncation)
add_compile_definitions(_POSIX_C_SOURCE=200809L)
# Fuzzing build (tests/fuzz, ./cfsim fuzz): every library gets libFuzzer's coverage
# instrumentation and the sanitizers; the fuzz executables add the libFuzzer runtime.
option(CFSIM_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only)" OFF)
if(CFSIM_FUZZ AND CMAKE_C_COMPILER_ID STREQUAL "Clang")
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(CFSIM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(CycloneDDS REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
pkg_check_modules(CBOR REQUIRED IMPORTED_TARGET libcbor)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
if(CFSIM_TESTS)
  pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)
endif()

set(CFSIM_BIN_DIR ${CMAKE_BINARY_DIR}/bin)
# A model library: pure C over plain structs, no DDS. Its files meet an #error if they include
# Cyclone's header or the IDL types, directly or through a runtime header (the guard directory is
# searched before the system's); the services that link it are unaffected.
# Every model library is recorded (CFSIM_MODEL_LIBRARIES): the registry links them all (they hold
# the parameter tables) and the SDK's library holds them all.
function(cfsim_model_library name)
  add_library(${name} STATIC ${ARGN})
  target_include_directories(${name} BEFORE PRIVATE ${CMAKE_SOURCE_DIR}/services/runtime/model_guard)
  set_property(GLOBAL APPEND PROPERTY CFSIM_MODEL_LIBRARIES ${name})
endfunction()

# Debian's python3 (with the python3-* packages ./cfsim installs) for the tests and tools, before
# any other python3 on PATH.
find_program(CFSIM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT CFSIM_PYTHON)
  find_program(CFSIM_PYTHON NAMES python3 REQUIRED)
endif()
# The paper's tables and the reference runs the validation and the tests compare against.
set(CFSIM_REFERENCE_DIR ${CMAKE_SOURCE_DIR}/data/reference)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CFSIM_BIN_DIR})

# The IDL's hash is compiled into every participant; the time-master refuses a mismatch.
file(SHA256 ${CMAKE_SOURCE_DIR}/idl/cfsim.idl CFSIM_IDL_SHA256)
string(SUBSTRING ${CFSIM_IDL_SHA256} 0 16 CFSIM_TYPE_HASH)
configure_file(services/runtime/cfs_build.h.in ${CMAKE_BINARY_DIR}/generated/cfs_build.h @ONLY)

idlc_generate(TARGET cfsim_idl FILES idl/cfsim.idl WARNINGS no-implicit-extensibility)


if(CFSIM_TESTS)
  enable_testing()
endif()

# Order matters: libraries first, then services and clients that link them, then tests.
foreach(dir
    services/runtime
    services/physics services/firmware services/controller services/sensors services/estimator
    services/odemodel services/timemaster services/gateway services/crtp services/mocap
    clients/trajectory clients/recorder clients/launcher clients/tools clients/client clients/fastdds
    sdk)
  if(EXISTS ${CMAKE_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# Every service of the registry needs its adapter library and its program.
get_property(CFSIM_SERVICE_ROLES GLOBAL PROPERTY CFSIM_SERVICE_ROLES)
foreach(role IN LISTS CFSIM_SERVICE_ROLES)
  foreach(target cfsim_${role}_service cfsim-${role})
    if(NOT TARGET ${target})
      message(FATAL_ERROR "services/runtime/cfs_service_registry.h names the service '${role}', "
                          "but no folder's CMakeLists.txt defines ${target}")
    endif()
  endforeach()
  # its cfs_service, from its registry line (services/runtime/CMakeLists.txt writes the file)
  target_sources(cfsim_${role}_service PRIVATE ${CMAKE_BINARY_DIR}/generated/cfs_service_${role}.c)
endforeach()
# Every model library is known only now: the registry's tables live in them.
get_property(CFSIM_MODEL_LIBRARIES GLOBAL PROPERTY CFSIM_MODEL_LIBRARIES)
target_link_libraries(cfsim_registry PUBLIC ${CFSIM_MODEL_LIBRARIES})

if(CFSIM_TESTS)
  add_subdirectory(tests)
endif()
