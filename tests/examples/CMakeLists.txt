# Minimal dashboards, built with the project so the README's examples cannot rot; the test
# Distributed.dynamic_types runs both against a real pam-plant.
# Generic: Fast DDS only; the types come from the publisher (TypeLookup / TypeObject).
add_executable(pam_dynamic_subscriber dynamic_subscriber.cpp)
target_link_libraries(pam_dynamic_subscriber PRIVATE fastrtps pam_warnings)
# With the project's generated types and DDS helper.
add_executable(pam_typed_subscriber typed_subscriber.cpp)
target_link_libraries(pam_typed_subscriber PRIVATE pam_dds pam_warnings)
