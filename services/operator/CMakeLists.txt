add_executable(pam-operator operator_app.cpp)
target_link_libraries(pam-operator PRIVATE pam_service pam_warnings)
