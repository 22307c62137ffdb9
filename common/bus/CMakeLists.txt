# pam_topic_table: every topic's row (name, type, idl/ file, profile, writers, readers, protection); no DDS.
add_library(pam_topic_table topic_table.cpp)
target_include_directories(pam_topic_table PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(pam_topic_table PRIVATE pam_warnings)

# pam_dds: the participant (with DDS Security when asked), typed writers/readers by profile name, topic names. Links Fast DDS.
add_library(pam_dds dds_context.cpp network.cpp reader_roster.cpp security.cpp session_key_cache.cpp rand_buffer.cpp)
target_include_directories(pam_dds PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_compile_definitions(pam_dds PRIVATE
  PAM_DEFAULT_DDS_PROFILES="${PROJECT_SOURCE_DIR}/deploy/profiles/pam_loopback.xml")
target_link_libraries(pam_dds PUBLIC pam_idl pam_topic_table fastrtps PRIVATE OpenSSL::Crypto spdlog::spdlog pam_warnings)
