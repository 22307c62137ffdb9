# pam_rig: the hardware side, apart from DDS: the register map, sensor faults, homing, the
# gateway, the Modbus TCP driver (libmodbus) and the rig emulator's core.
find_package(PkgConfig REQUIRED)
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus)
add_library(pam_rig
  register_codec.cpp
  sensor_guard.cpp
  homing.cpp
  gateway.cpp
  module_safety.cpp
  modbus_driver.cpp
  emulator.cpp
  setup.cpp)
target_include_directories(pam_rig PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(pam_rig PUBLIC pam_math pam_config PkgConfig::MODBUS PRIVATE pam_warnings)
