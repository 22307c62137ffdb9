# pam_service: the shared skeleton of the DDS services (flags, signals, health).
add_library(pam_service service_main.cpp rigs.cpp)
target_include_directories(pam_service PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pam_service PUBLIC pam_config pam_dds pam_wire pam_liveness pam_util CLI11::CLI11 spdlog::spdlog PRIVATE pam_version pam_warnings)

# pam_domain: what the services say to each other, as plain C++ (no DDS, no generated types): the
# wire's enumerations by name, the domain's messages, the one profile re-assembler.
add_library(pam_domain wire_enums.cpp profile_assembly.cpp)
target_include_directories(pam_domain PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pam_domain PUBLIC pam_sim_core pam_util PRIVATE pam_warnings)

# pam_wire: the one mapping between the domain and the IDL types, both directions (no DDS
# entities: the cores link it, and unit tests drive the cores through it without DDS).
add_library(pam_wire wire.cpp)
target_include_directories(pam_wire PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pam_wire PUBLIC pam_domain pam_idl pam_math PRIVATE pam_warnings)

# pam_liveness: the main loop's heartbeat for systemd (sd_notify, Debian's libsystemd) and pamctl.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
add_library(pam_liveness liveness.cpp)
target_include_directories(pam_liveness PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pam_liveness PUBLIC pam_util PRIVATE PkgConfig::SYSTEMD pam_warnings)

# pam_realtime: a realtime loop's process set-up from the experiment (memory lock, CPU affinity,
# SCHED_FIFO) and the priority-inheritance mutex (realtime.hpp).
add_library(pam_realtime realtime.cpp)
target_include_directories(pam_realtime PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pam_realtime PUBLIC pam_config PRIVATE pam_util spdlog::spdlog pam_warnings)
