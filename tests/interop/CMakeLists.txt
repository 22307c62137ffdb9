# Subscribers built with another vendor's DDS, from idl/ by that vendor's IDL compiler: the proof
# that a dashboard nobody here wrote reads the topics. Built only where the vendor is installed
# (deploy/setup.sh installs Debian's cyclonedds-dev, so CI has it).
find_package(CycloneDDS QUIET)
if(NOT CycloneDDS_FOUND)
  message(STATUS "Cyclone DDS not found: no pam_cyclone_subscriber (apt-get install cyclonedds-dev)")
  return()
endif()
idlc_generate(TARGET pam_cyclone_types
  FILES ${PROJECT_SOURCE_DIR}/idl/pam_plant.idl ${PROJECT_SOURCE_DIR}/idl/pam_telemetry.idl
  WARNINGS no-implicit-extensibility)
add_executable(pam_cyclone_subscriber cyclone_subscriber.c)
target_link_libraries(pam_cyclone_subscriber PRIVATE pam_cyclone_types CycloneDDS::ddsc)
set_target_properties(pam_cyclone_subscriber PROPERTIES C_STANDARD 11)
