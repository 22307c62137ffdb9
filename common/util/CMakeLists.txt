# pam_util: header-only helpers every layer may use (no dependencies): FNV-1a and the profile
# checksum, the monotonic clock.
add_library(pam_util INTERFACE)
target_include_directories(pam_util INTERFACE ${PROJECT_SOURCE_DIR}/common)
