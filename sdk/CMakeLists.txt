# The cfsim SDK: what `cmake --install` puts under a prefix so that a participant written out of
# tree (find_package(cfsim) or pkg-config cfsim) can run in place of a built-in one.
#   lib/libcfsim.a                  one static library: runtime, every model and its parameter
#                                   table, the built-in services, the IDL-generated types
#   include/cfsim/                  the runtime headers (cfs_*.h), cfsim.h (IDL types),
#                                   cfsim_version.h, sdk.h (umbrella)
#   lib/cmake/cfsim/                CMake package (cfsim::runtime, cfsim_add_golden_test)
#   lib/pkgconfig/cfsim.pc
#   bin/                            cfsim-launch, the time-master, recorder, services, tools
#   share/cfsim/{scenarios,qos}     built-in scenarios and Cyclone configuration templates
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(CFSIM_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/cfsim)
set(CFSIM_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/cfsim)
set(CFSIM_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/cfsim)

configure_file(cfsim_version.h.in ${CMAKE_BINARY_DIR}/generated/cfsim_version.h @ONLY)

# The aggregate: the objects of the in-tree static libraries, so the installed library has no
# dependency on how the tree is split into libraries.
# Every model library (cfsim_model_library) and every service of the registry
# (services/runtime/CMakeLists.txt reads cfs_service_registry.h) is a part.
get_property(model_libraries GLOBAL PROPERTY CFSIM_MODEL_LIBRARIES)
get_property(service_roles GLOBAL PROPERTY CFSIM_SERVICE_ROLES)
list(TRANSFORM service_roles REPLACE "(.+)" "cfsim_\\1_service" OUTPUT_VARIABLE service_libraries)
list(TRANSFORM service_roles PREPEND cfsim- OUTPUT_VARIABLE service_programs)
set(CFSIM_SDK_PARTS cfsim_param cfsim_core cfsim_runtime cfsim_registry cfsim_services
  ${model_libraries} ${service_libraries} cfsim_crtp_params)
set(sdk_objects "")
foreach(part ${CFSIM_SDK_PARTS})
  list(APPEND sdk_objects $<TARGET_OBJECTS:${part}>)
endforeach()
add_library(cfsim_sdk STATIC ${sdk_objects})
set_target_properties(cfsim_sdk PROPERTIES OUTPUT_NAME cfsim EXPORT_NAME runtime
  VERSION ${PROJECT_VERSION} LINKER_LANGUAGE CXX)
# the IDL-generated cfsim.c comes with cfsim_idl's interface sources
target_link_libraries(cfsim_sdk PRIVATE $<BUILD_INTERFACE:cfsim_idl>)
target_link_libraries(cfsim_sdk PUBLIC CycloneDDS::ddsc
  $<BUILD_INTERFACE:PkgConfig::CBOR> $<BUILD_INTERFACE:PkgConfig::YAML>
  $<BUILD_INTERFACE:PkgConfig::BULLET> $<INSTALL_INTERFACE:PkgConfig::cfsim_deps> stdc++ m)
target_include_directories(cfsim_sdk INTERFACE
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}> $<INSTALL_INTERFACE:${CFSIM_INSTALL_INCLUDEDIR}>)

install(TARGETS cfsim_sdk EXPORT cfsimTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT cfsimTargets NAMESPACE cfsim:: DESTINATION ${CFSIM_INSTALL_CMAKEDIR})

# Public headers: the runtime's own names (cfs_*.h), unchanged, under include/cfsim/.
set(rt ${CMAKE_SOURCE_DIR}/services/runtime)
install(FILES
  ${rt}/cfs_participant.h ${rt}/cfs_run.h ${rt}/cfs_scenario.h ${rt}/cfs_param.h
  ${rt}/cfs_services.h ${rt}/cfs_types.h ${rt}/cfs_log.h ${rt}/cfs_units.h ${rt}/cfs_sched.h
  ${rt}/cfs_time.h ${rt}/cfs_node.h ${rt}/cfs_registry.h ${rt}/cfs_fused.h ${rt}/cfs_export.h
  ${rt}/cfs_cli.h ${rt}/cfs_service_registry.h
  ${CMAKE_BINARY_DIR}/cfsim.h ${CMAKE_BINARY_DIR}/generated/cfsim_version.h
  ${CMAKE_CURRENT_SOURCE_DIR}/sdk.h
  DESTINATION ${CFSIM_INSTALL_INCLUDEDIR})

configure_package_config_file(cfsimConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/cfsimConfig.cmake
  INSTALL_DESTINATION ${CFSIM_INSTALL_CMAKEDIR}
  PATH_VARS CMAKE_INSTALL_BINDIR CFSIM_INSTALL_DATADIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/cfsimConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/cfsimConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/cfsimConfigVersion.cmake cfsimGolden.cmake cfsim_golden_run.cmake
  DESTINATION ${CFSIM_INSTALL_CMAKEDIR})

set(CFSIM_PC_TO_PREFIX "")
string(REPLACE "/" ";" pc_parts "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
foreach(part ${pc_parts})
  string(APPEND CFSIM_PC_TO_PREFIX "/..")
endforeach()
configure_file(cfsim.pc.in ${CMAKE_CURRENT_BINARY_DIR}/cfsim.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/cfsim.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# The programs a run needs (cfsim-launch finds the others beside itself), and the tools.
foreach(prog cfsim-launch cfsim-timemaster cfsim-recorder ${service_programs} cfsim-gateway
    cfsim-device cfsim-check cfsim-logdump cfsim-export cfsim-compare cfsim-params)
  if(TARGET ${prog})
    install(TARGETS ${prog} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()
install(DIRECTORY ${CMAKE_SOURCE_DIR}/services/scenarios/ DESTINATION ${CFSIM_INSTALL_DATADIR}/scenarios
  FILES_MATCHING PATTERN "*.yaml")
install(FILES ${CMAKE_SOURCE_DIR}/qos/loopback.xml.in ${CMAKE_SOURCE_DIR}/qos/lan.xml.in
  DESTINATION ${CFSIM_INSTALL_DATADIR}/qos)

# Policies from Python or C (issue 21): libcfsim-client and its headers, the cfsim Python
# package where Debian's python3 finds it with PYTHONPATH=PREFIX/lib/python3/dist-packages,
# the IDL for other DDS programs, the programs an object: crazyflie run needs, the example.
#   lib/libcfsim-client.so, include/cfsim/cfsim_client.h, cfsim_vec.h
#   lib/python3/dist-packages/cfsim/   (with _install.py: where the library and programs are)
#   share/cfsim/idl/cfsim.idl, share/cfsim/examples/hover_policy.py
if(TARGET cfsim-client)
  install(TARGETS cfsim-client LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(FILES ${CMAKE_SOURCE_DIR}/clients/client/cfsim_client.h
    ${CMAKE_SOURCE_DIR}/clients/client/cfsim_vec.h DESTINATION ${CFSIM_INSTALL_INCLUDEDIR})
  set(CFSIM_PY_DIR lib/python3/dist-packages)
  install(DIRECTORY ${CMAKE_SOURCE_DIR}/clients/python/cfsim DESTINATION ${CFSIM_PY_DIR}
    FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
  configure_file(${CMAKE_SOURCE_DIR}/clients/python/_install.py.in
    ${CMAKE_CURRENT_BINARY_DIR}/_install.py @ONLY)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/_install.py DESTINATION ${CFSIM_PY_DIR}/cfsim)
  install(FILES ${CMAKE_SOURCE_DIR}/clients/python/examples/hover_policy.py
    DESTINATION ${CFSIM_INSTALL_DATADIR}/examples)
endif()
install(FILES ${CMAKE_SOURCE_DIR}/idl/cfsim.idl DESTINATION ${CFSIM_INSTALL_DATADIR}/idl)
foreach(prog cfsim-crtp cfsim-fakecf)
  if(TARGET ${prog})
    install(TARGETS ${prog} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()
