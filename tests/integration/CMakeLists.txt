# Integration tests: the real services started by deploy/pamctl, each test on its own DDS domain
# and rig, on loopback only, bounded in time, cleaning up every process it started.
add_executable(pam_inject inject.cpp)
target_link_libraries(pam_inject PRIVATE pam_dds CLI11::CLI11 pam_warnings)
add_executable(pam_intruder intruder.cpp)
target_link_libraries(pam_intruder PRIVATE pam_dds CLI11::CLI11 pam_warnings)
add_executable(pam_forge forge.cpp)
target_link_libraries(pam_forge PRIVATE pam_dds CLI11::CLI11 pam_warnings)
target_include_directories(pam_intruder PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_include_directories(pam_forge PRIVATE ${PROJECT_SOURCE_DIR}/tests)
# Test tools, at -O1 in an optimised build as the test programs are (tests/CMakeLists.txt, pam_test):
# 10-11 s each to compile at -O3 (2026-12-24), none of them timed.
if(CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo)$")
  foreach(tool pam_inject pam_intruder pam_forge)
    target_compile_options(${tool} PRIVATE -O1)
  endforeach()
endif()

# One ctest per script. Each test has its own DDS domain, rig, run folder, emulator port and live-page
# port (lib.sh), so the lockstep ones run two at a time under ctest -j2 (tests/README.md, "Tiers").
# Those that assert a real-time deadline, or make network namespaces, run alone (SERIAL: RUN_SERIAL),
# since a second test's load would be part of what they measure. Tier: service, or long (LONG: over
# 60 s on the CI VM, tests/bench/suite_time.sh).
function(pam_service_tests prefix timeout)
  cmake_parse_arguments(S "SERIAL" "" "TESTS;LONG" ${ARGN})
  foreach(t ${S_TESTS})
    if(prefix)
      set(name ${prefix}.${t})
    else()
      set(name ${t})
    endif()
    add_test(NAME ${name} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/${t}.sh)
    set(tier service)
    if(t IN_LIST S_LONG)
      set(tier long)
    endif()
    set_tests_properties(${name} PROPERTIES TIMEOUT ${timeout} ENVIRONMENT "PAM_BUILD_DIR=${PROJECT_BINARY_DIR}"
                                            LABELS ${tier} SKIP_RETURN_CODE 77)
    if(S_SERIAL)
      set_tests_properties(${name} PROPERTIES RUN_SERIAL TRUE)
    endif()
  endforeach()
endfunction()

pam_service_tests(Distributed 400 TESTS
  equivalence full_trial controller_crash memory_crash monitor_restart bad_input live_page dynamic_types liveness chaos
  store_faults stuck_reader security topic_tools cyclone_subscriber record_replay foxglove_live
  LONG chaos)
pam_service_tests(Distributed 400 SERIAL TESTS realtime_short)
# The hardware gateway against pam-rig-emulator (Modbus TCP on 127.0.0.1), realtime at 5 ms.
pam_service_tests(GatewayRig 600 SERIAL TESTS
  gateway_run gateway_controller_crash plant_killed gateway_sensor_faults gateway_sigterm fault_survives_restart)
# These two run no loop and assert no deadline (a start-up error within 5 s): beside other tests.
pam_service_tests(GatewayRig 600 TESTS gateway_startup_errors module_watchdog_refused)
# Reads its recording with the node reference readers of tests/tools.
set_tests_properties(Distributed.record_replay Distributed.foxglove_live PROPERTIES FIXTURES_REQUIRED pam_npm)

# Several hosts (issue 15): three network namespaces with veth pairs to a bridge, on TEST-NET-1
# (tests/integration/netns_lib.sh), made and removed by each test; root needed (skipped with a
# message, exit 77, where namespaces cannot be made). Traffic leaves loopback only on those veths.
# Each test's namespaces are its own (named by its pid), with their own network stacks, addresses and
# firewalls, and its own DDS domain: the lockstep ones run beside other tests, the real-time one alone.
# (multi_host_rigs ran alone after "no live page" beside other tests: that was its `curl | grep -q`
# under pipefail, dd4981f, not the load.)
pam_service_tests("" 600 TESTS multi_host_simple multi_host_servers multi_host_faults multi_host_rigs)
pam_service_tests("" 600 SERIAL TESTS multi_host_gateway)

# What the longer lockstep tests cost (seconds, in-tree `ctest -j2` on the 2-core VM, 2026-12-21):
# ctest starts the costliest first, which it otherwise does only from the records of an earlier run
# (Testing/Temporary/CTestCostData.txt); a fresh clone has none and ran them in the order they were
# added, so that a long one could start last beside nothing (issue 25).
foreach(cost IN ITEMS Distributed.controller_crash=87 Distributed.chaos=85 Distributed.equivalence=44
                      Distributed.bad_input=44 Distributed.topic_tools=40 Distributed.memory_crash=32
                      Distributed.full_trial=28 Distributed.record_replay=28 Distributed.store_faults=28
                      Distributed.security=26 Distributed.liveness=25 Distributed.monitor_restart=20
                      Distributed.live_page=20 Distributed.dynamic_types=19
                      multi_host_faults=41 multi_host_servers=17 multi_host_simple=16)
  string(REPLACE "=" ";" kv ${cost})
  list(GET kv 0 name)
  list(GET kv 1 seconds)
  set_tests_properties(${name} PROPERTIES COST ${seconds})
endforeach()
