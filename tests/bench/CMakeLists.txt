find_package(benchmark REQUIRED)
add_executable(pam_bench step_bench.cpp)
target_link_libraries(pam_bench PRIVATE pam_math pam_sim_core pam_config benchmark::benchmark pam_warnings)
