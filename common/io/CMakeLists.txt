# pam_io: run files (summary.csv, traces), the CSV trajectory reader and the MCAP writer and reader
# (zstd chunks: libzstd). No DDS.
add_library(pam_io reference_csv.cpp run_files.cpp mcap_writer.cpp mcap_reader.cpp)
target_include_directories(pam_io PUBLIC ${PROJECT_SOURCE_DIR}/common)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET GLOBAL libzstd)  # GLOBAL: pam_store and tests/bench use it too
target_link_libraries(pam_io PUBLIC pam_math pam_sim_core PRIVATE pam_warnings PkgConfig::ZSTD)
# Compiled file by file in a unity build (CMAKE_UNITY_BUILD): the MCAP reader and writer share file-local names.
set_target_properties(pam_io PROPERTIES UNITY_BUILD OFF)
