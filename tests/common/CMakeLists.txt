pam_test(pam_math_test
  SOURCES
    math/saturation_test.cpp
    math/fuzzy_system_test.cpp
    math/filtering_error_test.cpp
    math/adaptive_ilc_law_test.cpp
    math/pd_ilc_law_test.cpp
    math/pam_plant_test.cpp
    math/reference_test.cpp
    math/metrics_test.cpp
    math/rng_test.cpp
    math/velocity_estimator_test.cpp
  LIBS pam_math)

# Its own program: it replaces the global operator new to count allocations.
pam_test(pam_math_alloc_test SOURCES math/step_allocation_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/counting_alloc.cpp LIBS pam_math)

pam_test(pam_config_test SOURCES config/experiment_config_test.cpp LIBS pam_config)
target_compile_definitions(pam_config_test PRIVATE PAM_TEST_DATA_DIR="${CMAKE_CURRENT_BINARY_DIR}")

pam_test(pam_io_test SOURCES io/run_files_test.cpp io/reference_csv_test.cpp LIBS pam_io)
target_compile_definitions(pam_io_test PRIVATE PAM_TEST_DATA_DIR="${CMAKE_CURRENT_BINARY_DIR}")

pam_test(pam_mcap_writer_test SOURCES io/mcap_writer_test.cpp LIBS pam_io PkgConfig::ZSTD)
target_compile_definitions(pam_mcap_writer_test PRIVATE PAM_TEST_DATA_DIR="${CMAKE_CURRENT_BINARY_DIR}")
pam_test(pam_mcap_reader_test SOURCES io/mcap_reader_test.cpp LIBS pam_io PkgConfig::ZSTD)
target_compile_definitions(pam_mcap_reader_test PRIVATE PAM_TEST_DATA_DIR="${CMAKE_CURRENT_BINARY_DIR}")

pam_test(pam_sim_core_test SOURCES sim/sim_runner_test.cpp sim/long_run_test.cpp LIBS pam_sim_core pam_config)
target_compile_definitions(pam_sim_core_test PRIVATE PAM_EXPERIMENTS_DIR="${PROJECT_SOURCE_DIR}/deploy/experiments")
add_subdirectory(store)
add_subdirectory(bus)

pam_test(pam_rig_test
  SOURCES rig/register_codec_test.cpp rig/sensor_guard_test.cpp rig/emulator_test.cpp rig/gateway_test.cpp
  rig/module_safety_test.cpp
  LIBS pam_rig)

# common/util's helpers that touch the system (/proc): sockets bound on 127.0.0.1, nothing sent.
pam_test(pam_util_test SOURCES util/udp_sockets_test.cpp util/clock_test.cpp util/resend_test.cpp LIBS pam_util)
