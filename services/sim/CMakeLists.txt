add_library(pam_sim_cli sim_cli.cpp)
target_include_directories(pam_sim_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pam_sim_cli PUBLIC pam_config PRIVATE pam_io pam_sim_core pam_version CLI11::CLI11 pam_warnings)

add_executable(pam-sim main.cpp)
target_link_libraries(pam-sim PRIVATE pam_sim_cli pam_warnings)
