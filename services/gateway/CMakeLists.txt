# cfsim-gateway (a participant forwarding a service's steps to a device over UDP) and
# cfsim-device (the device: the service's model behind the wire format, no DDS).
# The wire codec and the socket helpers are pure C (libcbor, POSIX); see WIRE.md.
add_library(cfsim_gateway_wire STATIC gw_wire.c gw_udp.c)
target_include_directories(cfsim_gateway_wire PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                                                  ${CMAKE_SOURCE_DIR}/services/runtime)
# cfsim_core for cfs_cbor's decoder, the one the run log uses
target_link_libraries(cfsim_gateway_wire PUBLIC cfsim_core PkgConfig::CBOR m)

# What gateway and device share about a participant: port shapes, samples, hello contents.
add_library(cfsim_gateway_task STATIC gw_task.c)
target_link_libraries(cfsim_gateway_task PUBLIC cfsim_gateway_wire cfsim_services)

add_executable(cfsim-gateway gateway_main.c)
target_link_libraries(cfsim-gateway PRIVATE cfsim_gateway_task)
add_executable(cfsim-device device_main.c)
target_link_libraries(cfsim-device PRIVATE cfsim_gateway_task)
