# pam_config: the experiment schema, YAML loading and validation.
add_library(pam_config experiment_config.cpp)
target_include_directories(pam_config PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(pam_config PUBLIC pam_math pam_sim_core pam_io PRIVATE yaml-cpp pam_warnings)
