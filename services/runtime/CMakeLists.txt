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

add_library(cfsim_runtime STATIC cfs_node.c cfs_exec.c cfs_types.c cfs_runlog.c cfs_fused.c
  ${CMAKE_SOURCE_DIR}/qos/cfs_qos.c)
target_include_directories(cfsim_runtime PUBLIC ${CMAKE_SOURCE_DIR}/qos)
target_link_libraries(cfsim_runtime PUBLIC cfsim_core cfsim_registry cfsim_idl CycloneDDS::ddsc)

# The tables live with their models; linking them here pulls in only the table objects' files.
add_library(cfsim_registry STATIC cfs_registry.c cfs_test_params.c)
target_link_libraries(cfsim_registry PUBLIC cfsim_core cfsim_physics_model cfsim_controller_model
  cfsim_sensors_model cfsim_estimator_model cfsim_trajectory_model cfsim_odemodel_model
  cfsim_firmware_model cfsim_firmware_plant cfsim_crtp_params)

# Every built-in service in one library, for the fused runner (one process, no DDS).
add_library(cfsim_services STATIC cfs_services.c)
target_link_libraries(cfsim_services PUBLIC cfsim_physics_service cfsim_controller_service
  cfsim_sensors_service cfsim_estimator_service cfsim_odemodel_service cfsim_trajectory_service)
