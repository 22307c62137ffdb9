find_package(SQLite3 REQUIRED)
pam_test(pam_store_test SOURCES profile_store_test.cpp LIBS pam_store SQLite::SQLite3)
target_compile_definitions(pam_store_test PRIVATE PAM_TEST_DATA_DIR="${CMAKE_CURRENT_BINARY_DIR}")
pam_test(pam_profile_codec_test SOURCES profile_codec_test.cpp retention_policy_test.cpp LIBS pam_store)
