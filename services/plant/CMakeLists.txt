add_library(pam_plant_core plant_core.cpp gateway_backend.cpp)
target_include_directories(pam_plant_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pam_plant_core PUBLIC pam_math pam_config pam_rig pam_wire_enums PRIVATE pam_util pam_warnings)

add_executable(pam-plant plant_app.cpp)
target_link_libraries(pam-plant PRIVATE pam_plant_core pam_service pam_warnings)
