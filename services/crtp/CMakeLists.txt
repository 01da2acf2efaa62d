# The CRTP object: cfsim-crtp (the `object: crazyflie` participant) and cfsim-fakecf (a
# Crazyflie stand-in on UDP flying the white-box model). crtp.c is the pure packet codec.
add_library(cfsim_crtp_params STATIC crtp_params.c)
target_link_libraries(cfsim_crtp_params PUBLIC cfsim_param)
target_include_directories(cfsim_crtp_params PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_library(cfsim_crtp STATIC crtp.c)
target_include_directories(cfsim_crtp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cfsim_crtp PUBLIC m)

# The Crazyflie's side of CRTP (what the firmware answers, its commander and high-level
# commander's planner): pure, over the firmware model's types.
add_library(cfsim_crtp_device STATIC crtp_device.c crtp_planner.c)
target_link_libraries(cfsim_crtp_device PUBLIC cfsim_crtp cfsim_firmware_model m)

# The host side of a connection and the links (UDP through the gateway's socket helpers).
# radio:// needs libusb (the driver installs it; without it radio links are refused, named).
add_library(cfsim_crtp_session STATIC crtp_session.c crtp_link.c crtp_radio.c)
target_link_libraries(cfsim_crtp_session PUBLIC cfsim_crtp cfsim_gateway_wire)
pkg_check_modules(LIBUSB IMPORTED_TARGET libusb-1.0)
if(LIBUSB_FOUND)
  target_compile_definitions(cfsim_crtp_session PRIVATE CRTP_HAVE_LIBUSB)
  target_link_libraries(cfsim_crtp_session PUBLIC PkgConfig::LIBUSB)
endif()

find_package(Threads REQUIRED)
add_executable(cfsim-crtp crtp_main.c)
target_link_libraries(cfsim-crtp PRIVATE cfsim_crtp_session cfsim_crtp_params cfsim_runtime
  cfsim_services cfsim_attitude_math Threads::Threads)
add_executable(cfsim-fakecf fakecf_main.c)
target_link_libraries(cfsim-fakecf PRIVATE cfsim_crtp_device cfsim_crtp_session cfsim_services
  cfsim_runtime cfsim_firmware_model cfsim_mocap_model)
