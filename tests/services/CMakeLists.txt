pam_test(pam_sim_service_test SOURCES sim/sim_app_test.cpp LIBS pam_sim_app pam_io)
target_compile_definitions(pam_sim_service_test PRIVATE
  PAM_SIM_BINARY="$<TARGET_FILE:pam-sim>" PAM_TEST_DATA_DIR="${CMAKE_CURRENT_BINARY_DIR}")
add_dependencies(pam_sim_service_test pam-sim)
