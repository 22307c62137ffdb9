# pam_sim_core: the in-process experiment runner (plant + law + metrics), no I/O.
add_library(pam_sim_core sim_runner.cpp)
target_include_directories(pam_sim_core PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(pam_sim_core PUBLIC pam_math PRIVATE pam_warnings)
