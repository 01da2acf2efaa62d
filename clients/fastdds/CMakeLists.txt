# External clients on a second DDS vendor, eProsima Fast DDS (C++: Fast DDS has no C API).
# Their types are generated at build time by fastddsgen from the same idl/cfsim.idl.
find_package(fastcdr QUIET)
find_package(fastrtps QUIET)
find_program(CFSIM_FASTDDSGEN fastddsgen)
if(NOT fastcdr_FOUND OR NOT fastrtps_FOUND OR NOT CFSIM_FASTDDSGEN)
  message(STATUS "cfsim: Fast DDS not found (Debian: libfastrtps-dev fastddsgen; ./cfsim installs "
                 "them): cfsim-fastdds-observe and cfsim-fastdds-trajectory are not built")
  return()
endif()
message(STATUS "cfsim: Fast DDS ${fastrtps_VERSION} found: building the Fast DDS clients")

set(FDDS_GEN ${CMAKE_CURRENT_BINARY_DIR}/idl)
set(FDDS_GEN_FILES ${FDDS_GEN}/cfsim.cxx ${FDDS_GEN}/cfsim.h ${FDDS_GEN}/cfsimPubSubTypes.cxx
                   ${FDDS_GEN}/cfsimPubSubTypes.h)
add_custom_command(
  OUTPUT ${FDDS_GEN_FILES}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${FDDS_GEN}
  COMMAND ${CFSIM_FASTDDSGEN} -replace -d ${FDDS_GEN} ${CMAKE_SOURCE_DIR}/idl/cfsim.idl
  DEPENDS ${CMAKE_SOURCE_DIR}/idl/cfsim.idl
  COMMENT "fastddsgen: Fast DDS types from idl/cfsim.idl")
add_library(cfsim_fastdds_types STATIC ${FDDS_GEN}/cfsim.cxx ${FDDS_GEN}/cfsimPubSubTypes.cxx
                                       fdds_dds.cpp)
# generated code is not ours to warn about
target_include_directories(cfsim_fastdds_types SYSTEM PUBLIC ${FDDS_GEN})
target_include_directories(cfsim_fastdds_types PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cfsim_fastdds_types PUBLIC fastrtps fastcdr)

# The trajectory service itself, as a plain C library (its Cyclone types stay inside).
add_library(cfsim_fastdds_role STATIC fdds_role.c)
target_link_libraries(cfsim_fastdds_role PRIVATE cfsim_trajectory_service) # trajectory_service alone

add_executable(cfsim-fastdds-observe observe.cpp)
target_link_libraries(cfsim-fastdds-observe PRIVATE cfsim_fastdds_types cfsim_core)

add_executable(cfsim-fastdds-trajectory trajectory.cpp)
target_link_libraries(cfsim-fastdds-trajectory PRIVATE cfsim_fastdds_types cfsim_fastdds_role cfsim_core)
# only Fast DDS on the wire: Cyclone's library is not needed by what the role library uses
target_link_options(cfsim-fastdds-trajectory PRIVATE -Wl,--as-needed)
