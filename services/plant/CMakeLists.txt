# pam_plant_core: pam-plant apart from DDS. The trial lifecycle and safety (plant_core), the service
# loop (plant_service), the backends and their registry by name (backend_registry.cpp).
add_library(pam_plant_core plant_core.cpp plant_service.cpp backend_registry.cpp gateway_backend.cpp
  safety_record.cpp)
target_include_directories(pam_plant_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pam_plant_core PUBLIC pam_math pam_config pam_rig pam_domain pam_wire
  pam_util PRIVATE spdlog::spdlog pam_warnings)

add_executable(pam-plant plant_app.cpp)
target_link_libraries(pam-plant PRIVATE pam_plant_core pam_service pam_realtime pam_warnings)
