# cfsim_core: DDS-free shared code (parameters, scenarios, schedule arithmetic, CBOR log).
# cfsim_runtime: the DDS participant lifecycle every service links.
# cfsim_registry: every parameter table, for whole-scenario checks (launcher, time-master).
# cfsim_param: the parameter-table helpers alone (no dependencies), for the model libraries.
add_library(cfsim_param STATIC cfs_param.c)
target_include_directories(cfsim_param PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

set(CORE_SOURCES cfs_scenario.c cfs_sched.c cfs_plan.c cfs_run.c cfs_episode.c cfs_cli.c cfs_version.c
  cfs_cbor.c)
foreach(src cfs_log.c cfs_export.c cfs_topic_export.c)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${src} AND NOT CFSIM_SKIP_${src})
    list(APPEND CORE_SOURCES ${src})
  endif()
endforeach()
add_library(cfsim_core STATIC ${CORE_SOURCES})
target_include_directories(cfsim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(cfsim_core PUBLIC cfsim_param PkgConfig::CBOR PkgConfig::YAML m)
# The git revision --version prints, refreshed on every build (rewritten only when it changes).
add_custom_target(cfsim_revision
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/cfs_revision.h
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cfs_revision.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/cfs_revision.h)
add_dependencies(cfsim_core cfsim_revision)

add_library(cfsim_runtime STATIC cfs_node.c cfs_core.c cfs_exec.c cfs_types.c cfs_runlog.c cfs_fused.c
  ${CMAKE_SOURCE_DIR}/qos/cfs_qos.c)
target_include_directories(cfsim_runtime PUBLIC ${CMAKE_SOURCE_DIR}/qos)
target_link_libraries(cfsim_runtime PUBLIC cfsim_core cfsim_registry cfsim_idl CycloneDDS::ddsc)

# The roles of the service registry (cfs_service_registry.h, one `X(role, ...` line each), in
# its order: CFSIM_SERVICE_ROLES, for the service libraries linked here and the programs the
# SDK installs. A service's adapter library is cfsim_<role>_service, its program cfsim-<role>.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/cfs_service_registry.h registry)
string(REGEX MATCHALL "\n  X\\([a-z0-9_]+," registry_lines "${registry}")
set(roles "")
foreach(line IN LISTS registry_lines)
  string(REGEX REPLACE "^\n  X\\(([a-z0-9_]+),$" "\\1" role "${line}")
  list(APPEND roles ${role})
endforeach()
set_property(GLOBAL PROPERTY CFSIM_SERVICE_ROLES ${roles})
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/cfs_service_registry.h)

# The tables live with their models (every cfsim_model_library, linked at the end of the top
# CMakeLists.txt) and crtp's; linking them here pulls in only the table objects' files.
add_library(cfsim_registry STATIC cfs_registry.c cfs_test_params.c)
find_package(Threads REQUIRED)
target_link_libraries(cfsim_registry PUBLIC cfsim_core cfsim_crtp_params Threads::Threads)

# Every built-in service in one library (the registry's, cfs_services.c): the service programs,
# the fused runner (one process, no DDS), the gateway and the device.
add_library(cfsim_services STATIC cfs_services.c)
list(TRANSFORM roles APPEND _service OUTPUT_VARIABLE service_libraries)
list(TRANSFORM service_libraries PREPEND cfsim_)
target_link_libraries(cfsim_services PUBLIC ${service_libraries})
