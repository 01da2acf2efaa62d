# libcfsim-client: the agnostic participant as a shared library (C API in cfsim_client.h; the
# Python binding in python/ loads it with ctypes).
add_library(cfsim-client SHARED cfsim_client.c cfsim_vec.c cfsim_task.c)
target_include_directories(cfsim-client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(cfsim-client PRIVATE cfsim_services cfsim_runtime cfsim_registry
  cfsim_trajectory_model cfsim_firmware_model PkgConfig::CAIRO Threads::Threads)
set_target_properties(cfsim-client PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib
  C_VISIBILITY_PRESET hidden)
# only the cfsim_client_* API is exported, not the static libraries inside it
target_link_options(cfsim-client PRIVATE -Wl,--exclude-libs,ALL)

# A C example and test driver: flies a scripted action sequence and prints the observations.
add_executable(cfsim-client-replay examples/replay.c)
target_link_libraries(cfsim-client-replay PRIVATE cfsim-client cfsim_core m)
