# pam-topic (pamctl topics | echo | hz | record | replay): the catalogue, JSON, rate, recording and
# replay pacing in pam_topic_tool (tested), the DDS shell in topic_app.cpp (the options; the stop
# handling is the services' own, service_main.hpp),
# one file per verb (topic_list, topic_echo, topic_hz over topic_session.hpp; topic_record,
# topic_info (info, recover), topic_replay) and topic_dds.hpp
# (readers, writers, discovery).
add_library(pam_topic_tool topic_tool.cpp recording.cpp idl_schema.cpp cdr_json.cpp)
target_include_directories(pam_topic_tool PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pam_topic_tool PUBLIC pam_idl pam_io pam_topic_table PRIVATE pam_util pam_warnings)
add_executable(pam-topic topic_app.cpp topic_list.cpp topic_echo.cpp topic_hz.cpp topic_record.cpp topic_info.cpp
               topic_replay.cpp)
target_link_libraries(pam-topic PRIVATE pam_topic_tool pam_service pam_dds pam_util pam_version CLI11::CLI11 pam_warnings)
