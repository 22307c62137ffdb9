# Files pam-ilc writes, read back with their formats' reference libraries (node, tests/tools/package.json).
add_executable(pam_mcap_sample mcap_sample.cpp)
target_link_libraries(pam_mcap_sample PRIVATE pam_io pam_warnings)
add_test(NAME Tools.mcap_reference_reader
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mcap_reference_check.sh $<TARGET_FILE:pam_mcap_sample>
          ${CMAKE_CURRENT_BINARY_DIR}/mcap_reference)
set_tests_properties(Tools.mcap_reference_reader PROPERTIES TIMEOUT 300 LABELS service)
# Their node packages, installed once before any test that uses them (ctest fixture "pam_npm").
add_test(NAME Tools.npm_install COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/npm_install.sh)
set_tests_properties(Tools.npm_install PROPERTIES TIMEOUT 300 FIXTURES_SETUP pam_npm LABELS service)
set_tests_properties(Tools.mcap_reference_reader PROPERTIES FIXTURES_REQUIRED pam_npm)
# A recording cut short made whole by pamctl record --recover, read by the reference reader.
add_test(NAME Tools.mcap_recover
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mcap_recover_check.sh $<TARGET_FILE:pam_mcap_sample> ${PROJECT_BINARY_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/mcap_recover)
set_tests_properties(Tools.mcap_recover PROPERTIES TIMEOUT 120 LABELS service FIXTURES_REQUIRED pam_npm)
