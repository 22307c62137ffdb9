add_library(pam_memory_server memory_server.cpp)
target_include_directories(pam_memory_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pam_memory_server PUBLIC pam_store PRIVATE pam_warnings)

add_executable(pam-memory memory_app.cpp)
target_link_libraries(pam-memory PRIVATE pam_memory_server pam_service pam_math pam_warnings)
