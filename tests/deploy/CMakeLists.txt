# The deploy/ tools: pamctl report on pam-sim output (no services, no DDS).
add_test(NAME Deploy.report COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report.sh)
set_tests_properties(Deploy.report PROPERTIES TIMEOUT 120 LABELS service ENVIRONMENT "PAM_BUILD_DIR=${PROJECT_BINARY_DIR}")
# pamctl keys, and the first secured run on a machine without a keystore (services: one at a time).
add_test(NAME Deploy.keys COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/keys.sh)
set_tests_properties(Deploy.keys PROPERTIES TIMEOUT 180 COST 43 LABELS service ENVIRONMENT "PAM_BUILD_DIR=${PROJECT_BINARY_DIR}"
  RESOURCE_LOCK pam_services)
# pamctl's command line: help, errors, the run started last, ROS_DISCOVERY_SERVER, run ending on down.
add_test(NAME Deploy.pamctl_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pamctl_cli.sh)
set_tests_properties(Deploy.pamctl_cli PROPERTIES TIMEOUT 240 LABELS service ENVIRONMENT "PAM_BUILD_DIR=${PROJECT_BINARY_DIR}"
  RESOURCE_LOCK pam_services)
# The systemd units as deploy/install.sh installs them into a DESTDIR: systemd-analyze security and verify.
add_test(NAME Deploy.units COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/units.sh)
set_tests_properties(Deploy.units PROPERTIES TIMEOUT 120 LABELS service ENVIRONMENT "PAM_BUILD_DIR=${PROJECT_BINARY_DIR}")
