# Writes OUT (pam_version.hpp): the commit and its date from git describe, run by the build each
# time (target pam_version_header), the file touched only when they change. Without git or outside a
# clone (a source archive): "unknown".
#   cmake -DSRC=<source dir> -DOUT=<header> -P version.cmake
set(describe "unknown")
set(date "unknown")
find_package(Git QUIET)
if(GIT_FOUND AND EXISTS "${SRC}/.git")
  execute_process(COMMAND "${GIT_EXECUTABLE}" -C "${SRC}" describe --always --dirty --abbrev=12
                  OUTPUT_VARIABLE d RESULT_VARIABLE rc OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(rc EQUAL 0 AND d)
    set(describe "${d}")
  endif()
  execute_process(COMMAND "${GIT_EXECUTABLE}" -C "${SRC}" log -1 --format=%cs
                  OUTPUT_VARIABLE d RESULT_VARIABLE rc OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(rc EQUAL 0 AND d)
    set(date "${d}")
  endif()
endif()
set(text "// Made by common/util/version.cmake at build time: do not edit.\n#pragma once\n#define PAM_GIT_DESCRIBE \"${describe}\"\n#define PAM_GIT_DATE \"${date}\"\n")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
else()
  set(old "")
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUT}" "${text}")
endif()
