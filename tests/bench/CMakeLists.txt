find_package(benchmark REQUIRED)
add_executable(pam_bench step_bench.cpp)
target_link_libraries(pam_bench PRIVATE pam_math pam_sim_core pam_config benchmark::benchmark pam_warnings)

add_executable(pam_roundtrip_bench roundtrip_bench.cpp)
target_link_libraries(pam_roundtrip_bench PRIVATE pam_dds pam_warnings)

add_executable(gateway_loop_bench gateway_loop_bench.cpp)
target_include_directories(gateway_loop_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(gateway_loop_bench PRIVATE pam_rig pam_sim_core pam_config CLI11::CLI11 pam_warnings)

add_executable(modbus_poll_bench modbus_poll_bench.cpp)
target_link_libraries(modbus_poll_bench PRIVATE pam_rig pam_config CLI11::CLI11 pam_warnings)

add_executable(long_run_bench long_run_bench.cpp)
target_link_libraries(long_run_bench PRIVATE pam_sim_core pam_config CLI11::CLI11 pam_warnings)

add_executable(learning_mechanism learning_mechanism.cpp)
target_link_libraries(learning_mechanism PRIVATE pam_sim_core pam_config CLI11::CLI11 pam_warnings)

add_executable(store_bench store_bench.cpp)
target_include_directories(store_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(store_bench PRIVATE pam_memory_server pam_sim_core pam_config CLI11::CLI11 PkgConfig::ZSTD pam_warnings)

add_executable(host_stall_bench host_stall_bench.cpp)
target_link_libraries(host_stall_bench PRIVATE CLI11::CLI11 Threads::Threads pam_warnings)

# Every program of this folder (so that one added later is built by pam_benches and checked by Bench.compile).
get_property(PAM_BENCH_TARGETS DIRECTORY PROPERTY BUILDSYSTEM_TARGETS)
add_custom_target(pam_benches DEPENDS ${PAM_BENCH_TARGETS})
# Bench.compile: each bench program's sources compiled with the build's own command line, -fsyntax-only
# (11 s instead of 48 s to compile them at -O3; the bench scripts build the programs they run).
add_test(NAME Bench.compile COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/compile_check.py
                                    ${PROJECT_BINARY_DIR} ${PAM_BENCH_TARGETS})
set_tests_properties(Bench.compile PROPERTIES LABELS service TIMEOUT 300)
