add_library(pam_monitor_core monitor_core.cpp)
target_include_directories(pam_monitor_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pam_monitor_core PUBLIC pam_io pam_config PRIVATE pam_warnings)

add_executable(pam-monitor monitor_app.cpp)
target_link_libraries(pam-monitor PRIVATE pam_monitor_core pam_service pam_warnings)
