# pam_store: the learned-parameter store (SQLite) of pam-memory. No DDS.
find_package(SQLite3 REQUIRED)
add_library(pam_store profile_store.cpp)
target_include_directories(pam_store PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(pam_store PUBLIC pam_util PRIVATE SQLite::SQLite3 pam_warnings)
