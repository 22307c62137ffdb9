# pam_store: the learned-parameter store (SQLite) of pam-memory. No DDS.
find_package(SQLite3 REQUIRED)
add_library(pam_store profile_store.cpp profile_store_damage.cpp profile_store_retention.cpp profile_codec.cpp)
target_include_directories(pam_store PUBLIC ${PROJECT_SOURCE_DIR}/common)
find_package(PkgConfig REQUIRED)
if(NOT TARGET PkgConfig::ZSTD)  # made by common/io
  pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET GLOBAL libzstd)
endif()
find_package(Threads REQUIRED)  # the codec's second thread, the checkpointer
target_link_libraries(pam_store PUBLIC pam_util Threads::Threads PRIVATE SQLite::SQLite3 PkgConfig::ZSTD pam_warnings)
