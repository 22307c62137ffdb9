# pam_config: the experiment schema, YAML loading and validation, the lineage identity.
#   schema.{hpp,cpp}  the engine: an Entry per key, lookup, parsing, range checks, errors
#   keys_law.cpp, keys_plant.cpp   every key with default, unit, range and description
#   yaml_io.cpp       YAML in and out, overrides, load_experiment
#   validate.cpp      cross-key checks, the reference factory (each law's and backend's own in their
#                     rows: keys_law.cpp, keys_plant.cpp, checks_gateway.cpp)
#   lineage.cpp       the lineage hash
add_library(pam_config schema.cpp keys_law.cpp keys_plant.cpp checks_gateway.cpp yaml_io.cpp validate.cpp lineage.cpp)
target_include_directories(pam_config PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(pam_config PUBLIC pam_math pam_sim_core pam_io PRIVATE pam_util yaml-cpp pam_warnings)
