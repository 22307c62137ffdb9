find_package(benchmark REQUIRED)
add_executable(pam_bench step_bench.cpp)
target_link_libraries(pam_bench PRIVATE pam_math pam_sim_core pam_config benchmark::benchmark pam_warnings)

add_executable(pam_roundtrip_bench roundtrip_bench.cpp)
target_link_libraries(pam_roundtrip_bench PRIVATE pam_dds pam_warnings)
