# pam_controller_core: the law's per-iteration work (ControllerCore), the protocol
# (ControllerSession) and pam-memory's client, driven through a ControllerPort: no DDS entities.
add_library(pam_controller_core controller_core.cpp controller_session.cpp memory_client.cpp)
target_include_directories(pam_controller_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pam_controller_core PUBLIC pam_sim_core pam_config pam_wire pam_io spdlog::spdlog
                      PRIVATE pam_warnings)

add_executable(pam-controller controller_app.cpp)
target_link_libraries(pam-controller PRIVATE pam_controller_core pam_service pam_realtime pam_warnings)
