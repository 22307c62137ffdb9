# pam_util: header-only helpers every layer may use (no dependencies): FNV-1a and the profile
# checksum, the monotonic clock, the JSON string escaper, the resend interval of a request.
add_library(pam_util INTERFACE)
target_include_directories(pam_util INTERFACE ${PROJECT_SOURCE_DIR}/common)

# pam_version: the text of every binary's --version (version.hpp). The commit comes from a header
# the build writes each time from git (version.cmake), rewritten only when the commit changes.
set(PAM_VERSION_HEADER ${PROJECT_BINARY_DIR}/generated/version/pam_version.hpp)
add_custom_target(pam_version_header
                  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${PAM_VERSION_HEADER}
                          -P ${CMAKE_CURRENT_SOURCE_DIR}/version.cmake
                  BYPRODUCTS ${PAM_VERSION_HEADER}
                  COMMENT "pam-ilc's commit for --version")
add_library(pam_version version.cpp)
add_dependencies(pam_version pam_version_header)
target_include_directories(pam_version PUBLIC ${PROJECT_SOURCE_DIR}/common PRIVATE ${PROJECT_BINARY_DIR}/generated/version)
target_compile_definitions(pam_version PRIVATE PAM_VERSION="${PROJECT_VERSION}")
target_link_libraries(pam_version PRIVATE pam_warnings)
