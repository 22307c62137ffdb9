# pam_io: run files (summary.csv, traces), the CSV trajectory reader and the MCAP writer. No DDS.
add_library(pam_io reference_csv.cpp run_files.cpp mcap_writer.cpp mcap_reader.cpp)
target_include_directories(pam_io PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(pam_io PUBLIC pam_math pam_sim_core PRIVATE pam_warnings)
