# pam_service: the shared skeleton of the DDS services (flags, signals, health).
add_library(pam_service service_main.cpp)
target_include_directories(pam_service PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pam_service PUBLIC pam_config pam_dds pam_util CLI11::CLI11 spdlog::spdlog PRIVATE pam_warnings)

# pam_wire: the one mapping between the domain and the IDL types, both directions, and the wire's
# enumerations by name (no DDS entities: cores link it, and unit tests drive them with it).
add_library(pam_wire_enums wire_enums.cpp)
target_include_directories(pam_wire_enums PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pam_wire_enums PRIVATE pam_warnings)
