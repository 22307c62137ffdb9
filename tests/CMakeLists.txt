find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per folder of the tree it mirrors.
function(pam_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main pam_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

add_subdirectory(common)
add_subdirectory(services)
add_subdirectory(idl)
add_subdirectory(integration)
add_subdirectory(examples)
add_subdirectory(deploy)
add_subdirectory(docs)  # the links between the markdown files
add_subdirectory(fuzz)  # PAM_FUZZ=ON (clang): the libFuzzer harnesses; otherwise only their smoke test (tests/fuzz/smoke.sh)
add_subdirectory(interop)  # another vendor's DDS (Cyclone) reading the topics
add_subdirectory(tools)  # reference readers (node) for the files pam-ilc writes
if(PAM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
