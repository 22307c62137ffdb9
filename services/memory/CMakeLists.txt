# pam_memory_server: pam-memory apart from DDS: requests on the store (MemoryServer), the service
# loop behind a MemoryPort (MemoryService), the list/export/delete tools (store_tool).
add_library(pam_memory_server memory_server.cpp memory_service.cpp store_tool.cpp)
target_include_directories(pam_memory_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pam_memory_server PUBLIC pam_store pam_wire pam_math pam_config spdlog::spdlog PRIVATE pam_warnings)

add_executable(pam-memory memory_app.cpp)
target_link_libraries(pam-memory PRIVATE pam_memory_server pam_service pam_realtime pam_warnings)
