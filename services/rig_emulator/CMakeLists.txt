add_library(pam_rig_server modbus_server.cpp)
target_include_directories(pam_rig_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pam_rig_server PUBLIC pam_rig PRIVATE pam_util spdlog::spdlog pam_warnings)

add_executable(pam-rig-emulator main.cpp)
target_link_libraries(pam-rig-emulator PRIVATE pam_rig_server pam_config pam_realtime pam_version CLI11::CLI11 spdlog::spdlog pam_warnings)
