# DDS types: fastddsgen generates C++ (with TypeObject, so generic tools can decode the topics)
# into the build tree at build time. Nothing generated is committed.
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(PAM_IDL_FILES pam_plant.idl pam_trial.idl pam_telemetry.idl pam_memory.idl pam_health.idl)
set(PAM_IDL_OUT ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(PAM_IDL_SOURCES)
foreach(idl ${PAM_IDL_FILES})
  get_filename_component(stem ${idl} NAME_WE)
  set(outputs
    ${PAM_IDL_OUT}/${stem}.cxx ${PAM_IDL_OUT}/${stem}.h
    ${PAM_IDL_OUT}/${stem}PubSubTypes.cxx ${PAM_IDL_OUT}/${stem}PubSubTypes.h
    ${PAM_IDL_OUT}/${stem}TypeObject.cxx ${PAM_IDL_OUT}/${stem}TypeObject.h)
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${PAM_IDL_OUT}
    COMMAND ${FASTDDSGEN} -typeobject -replace -d ${PAM_IDL_OUT} ${CMAKE_CURRENT_SOURCE_DIR}/${idl}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${idl}
    COMMENT "fastddsgen ${idl}"
    VERBATIM)
  list(APPEND PAM_IDL_SOURCES ${PAM_IDL_OUT}/${stem}.cxx ${PAM_IDL_OUT}/${stem}PubSubTypes.cxx
       ${PAM_IDL_OUT}/${stem}TypeObject.cxx)
endforeach()

add_library(pam_idl ${PAM_IDL_SOURCES})
add_library(pam::idl ALIAS pam_idl)
target_include_directories(pam_idl SYSTEM PUBLIC ${PAM_IDL_OUT})
target_link_libraries(pam_idl PUBLIC fastcdr fastrtps)
