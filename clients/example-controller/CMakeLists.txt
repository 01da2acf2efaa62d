# An attitude controller built OUT OF TREE against an installed cfsim SDK:
#   cmake -S clients/example-controller -B build-example -DCMAKE_PREFIX_PATH=<cfsim prefix>
#   cmake --build build-example && ctest --test-dir build-example
# It is not part of cfsim's own build.
cmake_minimum_required(VERSION 3.20)
project(cfsim_example_controller VERSION 1.0 LANGUAGES C)
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)

find_package(cfsim 0.1 REQUIRED)

add_executable(example-controller main.c state_feedback.c)
target_compile_options(example-controller PRIVATE -Wall -Wextra -Werror)
target_link_libraries(example-controller PRIVATE cfsim::runtime)

# The whole CI test: the lemniscate's first second with this controller, against its golden log.
enable_testing()
cfsim_add_golden_test(NAME lemniscate_golden SCENARIO paper/lemniscate
  PARTICIPANT example-controller ROLE controller GOLDEN golden/lemniscate-1s.cbor
  SET trajectory.rows=240 TOLERANCE state.pos_m=1e-9 rpy_deg=1e-6)
