find_package(SQLite3 REQUIRED)
pam_test(pam_sim_service_test TIER service SOURCES sim/sim_cli_test.cpp LIBS pam_sim_cli pam_io)  # runs pam-sim
target_compile_definitions(pam_sim_service_test PRIVATE
  PAM_SIM_BINARY="$<TARGET_FILE:pam-sim>" PAM_TEST_DATA_DIR="${CMAKE_CURRENT_BINARY_DIR}"
  PAM_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/sim/golden")
add_dependencies(pam_sim_service_test pam-sim)

# The DDS-free cores of the services.
pam_test(pam_plant_core_test SOURCES plant/plant_core_test.cpp plant/gateway_plant_test.cpp
  LIBS pam_plant_core pam_controller_core pam_sim_core pam_config)
# The plant's service loop against a recording port, the backend registry, plant.backend sim_lag.
pam_test(pam_plant_service_test SOURCES plant/plant_service_test.cpp plant/plant_realtime_test.cpp plant/backend_registry_test.cpp
  plant/sim_lag_backend_test.cpp plant/plant_safety_test.cpp LIBS pam_plant_core pam_controller_core pam_config pam_realtime
  spdlog::spdlog)
target_compile_definitions(pam_plant_service_test PRIVATE PAM_TEST_DATA_DIR="${CMAKE_CURRENT_BINARY_DIR}")

# Its own program: it replaces the global operator new to count allocations.
pam_test(pam_plant_alloc_test SOURCES plant/realtime_allocation_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/counting_alloc.cpp
  LIBS pam_plant_core pam_config spdlog::spdlog)

pam_test(pam_memory_server_test SOURCES memory/memory_server_test.cpp LIBS pam_memory_server pam_store pam_sim_core pam_config SQLite::SQLite3)
target_compile_definitions(pam_memory_server_test PRIVATE PAM_TEST_DATA_DIR="${CMAKE_CURRENT_BINARY_DIR}"
  PAM_FIXTURES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/memory/fixtures")

pam_test(pam_memory_service_test SOURCES memory/memory_service_test.cpp LIBS pam_memory_server)
target_compile_definitions(pam_memory_service_test PRIVATE PAM_TEST_DATA_DIR="${CMAKE_CURRENT_BINARY_DIR}")

pam_test(pam_profile_assembler_test SOURCES common/profile_assembler_test.cpp common/wire_test.cpp LIBS pam_wire)
pam_test(pam_liveness_test SOURCES common/liveness_test.cpp LIBS pam_liveness)
pam_test(pam_rigs_test SOURCES common/rigs_test.cpp LIBS pam_service)
pam_test(pam_stop_test TIER service SOURCES common/stop_test.cpp LIBS pam_service)  # a DDS participant
target_compile_definitions(pam_liveness_test PRIVATE PAM_TEST_DATA_DIR="${CMAKE_CURRENT_BINARY_DIR}")

pam_test(pam_monitor_core_test SOURCES monitor/monitor_core_test.cpp
  LIBS pam_monitor_core pam_sim_core pam_config pam_io pam_math)
target_compile_definitions(pam_monitor_core_test PRIVATE PAM_TEST_DATA_DIR="${CMAKE_CURRENT_BINARY_DIR}")

# The live page: JSON, decimation and the feed (no DDS, no HTTP), then the HTTP shell on 127.0.0.1.
pam_test(pam_live_feed_test SOURCES monitor/json_writer_test.cpp monitor/decimator_test.cpp monitor/live_feed_test.cpp
  LIBS pam_live_feed)
pam_test(pam_monitor_service_test SOURCES monitor/monitor_service_test.cpp LIBS pam_monitor_service)
target_compile_definitions(pam_monitor_service_test PRIVATE PAM_TEST_DATA_DIR="${CMAKE_CURRENT_BINARY_DIR}")
pam_test(pam_live_server_test SOURCES monitor/live_server_test.cpp LIBS pam_live_server PkgConfig::HTTPLIB)
target_compile_definitions(pam_live_server_test PRIVATE PAM_TEST_DATA_DIR="${CMAKE_CURRENT_BINARY_DIR}")

pam_test(pam_controller_core_test SOURCES controller/controller_core_test.cpp
  LIBS pam_controller_core pam_sim_core pam_config pam_math)
pam_test(pam_controller_session_test SOURCES controller/controller_session_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/support/counting_alloc.cpp LIBS pam_controller_core)
target_compile_definitions(pam_controller_session_test PRIVATE PAM_TEST_DATA_DIR="${CMAKE_CURRENT_BINARY_DIR}")

pam_test(pam_topic_tool_test SOURCES topic/topic_tool_test.cpp topic/recording_test.cpp topic/idl_schema_test.cpp
         topic/cdr_json_test.cpp LIBS pam_topic_tool)
pam_test(pam_topic_dispatch_test SOURCES topic/topic_dispatch_test.cpp LIBS pam_topic_tool pam_dds)
target_compile_definitions(pam_topic_tool_test PRIVATE PAM_ACCESS_CONF="${PROJECT_SOURCE_DIR}/deploy/security/access.conf")

# pam-foxglove: the protocol, and the WebSocket server with a websocketpp client on 127.0.0.1 (no DDS).
pam_test(pam_foxglove_test SOURCES foxglove/foxglove_protocol_test.cpp foxglove/foxglove_server_test.cpp
         LIBS pam_foxglove_core nlohmann_json::nlohmann_json)
target_include_directories(pam_foxglove_test PRIVATE ${WEBSOCKETPP_INCLUDE} ${ASIO_INCLUDE})
target_compile_definitions(pam_foxglove_test PRIVATE ASIO_STANDALONE)
