# DDS participants: the service tier; its cases share domain 75 and one test keystore, which some of
# them remove and make again (seen run two at a time: a writer refused while another case re-made
# the keystore), so one at a time.
pam_test(pam_dds_test TIER service LOCK pam_dds_test SOURCES dds_context_test.cpp network_test.cpp security_test.cpp LIBS pam_dds)
target_compile_definitions(pam_dds_test PRIVATE PAM_TEST_DATA_DIR="${CMAKE_CURRENT_BINARY_DIR}"
  PAM_PROFILES_DIR="${PROJECT_SOURCE_DIR}/deploy/profiles"
  PAM_KEYS_SCRIPT="${PROJECT_SOURCE_DIR}/deploy/security/pam-keys")
add_test(NAME DdsTraffic.GoesToLoopbackOnly
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/loopback_only.sh $<TARGET_FILE:pam_dds_test>)
set_tests_properties(DdsTraffic.GoesToLoopbackOnly PROPERTIES TIMEOUT 120 LABELS service RESOURCE_LOCK pam_dds_test)
# The topic table against access.conf, pam-keys's governance, the profiles and idl/ (no DDS).
pam_test(pam_topic_table_test SOURCES topic_table_test.cpp LIBS pam_topic_table)
target_compile_definitions(pam_topic_table_test PRIVATE PAM_ACCESS_CONF="${PROJECT_SOURCE_DIR}/deploy/security/access.conf"
  PAM_KEYS_SCRIPT="${PROJECT_SOURCE_DIR}/deploy/security/pam-keys" PAM_PROFILES_DIR="${PROJECT_SOURCE_DIR}/deploy/profiles"
  PAM_IDL_DIR="${PROJECT_SOURCE_DIR}/idl")
# The session key memo against libfastrtps's own derivation (no participant).
pam_test(pam_session_key_memo_test SOURCES session_key_cache_test.cpp LIBS pam_dds)
# The RAND_bytes buffer in front of libcrypto (no participant).
pam_test(pam_rand_buffer_test SOURCES rand_buffer_test.cpp LIBS pam_dds OpenSSL::Crypto)
