# odemodel: the Kooi black-box ODE object (docs/model/paper-2022.md section 6).
# cfsim_odemodel_model is the pure model part (no DDS); it needs only the header-only
# cfs_param.h from the runtime, so it does not link cfsim_core.
cfsim_model_library(cfsim_odemodel_model kooi_ode.c)
target_include_directories(cfsim_odemodel_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                                                       ${CMAKE_SOURCE_DIR}/services/runtime)
target_link_libraries(cfsim_odemodel_model PUBLIC cfsim_param m)

# --- DDS service executable (cfsim-odemodel): the lead appends it below this line ---
add_library(cfsim_odemodel_service STATIC odemodel_service.c)
target_link_libraries(cfsim_odemodel_service PUBLIC cfsim_odemodel_model cfsim_runtime)
add_executable(cfsim-odemodel main.c)
# its own service only (its cfs_service comes from its registry line into the adapter library)
target_link_libraries(cfsim-odemodel PRIVATE cfsim_odemodel_service)
