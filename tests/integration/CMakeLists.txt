# Integration tests: the real services started by deploy/pamctl, each test on its own DDS domain
# and rig, on loopback only, bounded in time, cleaning up every process it started.
add_executable(pam_inject inject.cpp)
target_link_libraries(pam_inject PRIVATE pam_dds CLI11::CLI11 pam_warnings)
add_executable(pam_intruder intruder.cpp)
target_link_libraries(pam_intruder PRIVATE pam_dds CLI11::CLI11 pam_warnings)

# One ctest per script, one at a time (RESOURCE_LOCK): four or five processes on two cores, and
# the watchdogs must not trip from load.
function(pam_service_tests prefix timeout)
  foreach(t ${ARGN})
    add_test(NAME ${prefix}.${t} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/${t}.sh)
    set_tests_properties(${prefix}.${t} PROPERTIES
      TIMEOUT ${timeout}
      ENVIRONMENT "PAM_BUILD_DIR=${PROJECT_BINARY_DIR}"
      RESOURCE_LOCK pam_services)
  endforeach()
endfunction()

pam_service_tests(Distributed 400
  equivalence full_trial controller_crash memory_crash monitor_restart bad_input live_page dynamic_types liveness chaos
  store_faults stuck_reader security topic_tools cyclone_subscriber record_replay realtime_short)
# The hardware gateway against pam-rig-emulator (Modbus TCP on 127.0.0.1), realtime at 5 ms.
pam_service_tests(GatewayRig 600
  gateway_run gateway_controller_crash plant_killed gateway_sensor_faults gateway_startup_errors gateway_sigterm
  fault_survives_restart module_watchdog_refused)
# Reads its recording with the node reference readers of tests/tools.
set_tests_properties(Distributed.record_replay PROPERTIES FIXTURES_REQUIRED pam_npm)

# Several hosts (issue 15): three network namespaces with veth pairs to a bridge, on TEST-NET-1
# (tests/integration/netns_lib.sh), made and removed by each test; root needed (skipped with a
# message, exit 77, where namespaces cannot be made). Traffic leaves loopback only on those veths.
foreach(t multi_host_simple multi_host_servers multi_host_faults multi_host_rigs multi_host_gateway)
  add_test(NAME ${t} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/${t}.sh)
  set_tests_properties(${t} PROPERTIES
    TIMEOUT 600
    SKIP_RETURN_CODE 77
    ENVIRONMENT "PAM_BUILD_DIR=${PROJECT_BINARY_DIR}"
    RESOURCE_LOCK pam_services)
endforeach()
