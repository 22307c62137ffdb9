# Integration tests: the real services started by deploy/pamctl, each test on its own DDS domain
# and rig, on loopback only, bounded in time, cleaning up every process it started.
add_executable(pam_inject inject.cpp)
target_link_libraries(pam_inject PRIVATE pam_dds CLI11::CLI11 pam_warnings)

set(PAM_SERVICE_TARGETS pam-sim pam-plant pam-controller pam-memory pam-monitor pam_inject)
foreach(t equivalence full_trial controller_crash memory_crash monitor_restart bad_input live_page dynamic_types)
  add_test(NAME Distributed.${t} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/${t}.sh)
  set_tests_properties(Distributed.${t} PROPERTIES
    TIMEOUT 400
    ENVIRONMENT "PAM_BUILD_DIR=${PROJECT_BINARY_DIR}"
    # One at a time: four services each on two cores; the watchdog must not trip from load.
    RESOURCE_LOCK pam_services)
endforeach()

# The hardware gateway against pam-rig-emulator (Modbus TCP on 127.0.0.1), realtime at 5 ms.
set(PAM_GATEWAY_TESTS gateway_run gateway_controller_crash gateway_plant_crash gateway_sensor_faults gateway_startup_errors
    gateway_sigterm)
foreach(t ${PAM_GATEWAY_TESTS})
  add_test(NAME GatewayRig.${t} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/${t}.sh)
  set_tests_properties(GatewayRig.${t} PROPERTIES
    TIMEOUT 600
    ENVIRONMENT "PAM_BUILD_DIR=${PROJECT_BINARY_DIR}"
    RESOURCE_LOCK pam_services)
endforeach()
