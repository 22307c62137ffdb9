find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per folder of the tree it mirrors.
# Every ctest test carries exactly one tier label (tests/README.md, "Tiers"): unit (no service or
# tool of ours started, the test binary aside; no DDS participant; under 5 s), service (the rest),
# long (over 60 s on the CI VM). Tests.tiers fails when one does not. A test binary's cases are
# unit unless TIER says otherwise. LOCK: the binary's cases share something (a keystore, a domain)
# and run one at a time (ctest's RESOURCE_LOCK), whatever -j.
function(pam_test name)
  cmake_parse_arguments(T "" "TIER;LOCK" "SOURCES;LIBS" ${ARGN})
  if(NOT T_TIER)
    set(T_TIER unit)
  endif()
  set(lock "")
  if(T_LOCK)
    set(lock RESOURCE_LOCK ${T_LOCK})
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main pam_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  # In the unity build (CMAKE_UNITY_BUILD, the default: CMakeLists.txt) a test program is one
  # translation unit: gtest's and the headers' inline code compiled and optimised once per program.
  if(CMAKE_UNITY_BUILD)
    set_target_properties(${name} PROPERTIES UNITY_BUILD_BATCH_SIZE 0)
    # (the files' fixtures in anonymous namespaces are then in an included file, which gcc warns of)
    target_compile_options(${name} PRIVATE -Wno-subobject-linkage)
  endif()
  # The test program's own code at -O1 in an optimised build (issue 25 item 3): the code under test is the
  # libraries', built as the build type says; a test body, gtest and the headers' inline code instantiated
  # here compile in 25-37 % less time at -O1 than at -O3 (pam_foxglove_test 17.2 -> 13.1 s, pam_math_test
  # 8.7 -> 5.5 s; 2026-12-24, AMD EPYC 2-core VM). Benchmarks (tests/bench) keep the build type's level.
  if(CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo)$")
    target_compile_options(${name} PRIVATE -O1)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${T_TIER} ${lock})
endfunction()

add_subdirectory(common)
add_subdirectory(services)
add_subdirectory(idl)
add_subdirectory(integration)
add_subdirectory(examples)
add_subdirectory(deploy)
add_subdirectory(docs)  # the links between the markdown files
add_subdirectory(style)  # the committed .clang-format, applied
add_subdirectory(fuzz)  # PAM_FUZZ=ON (clang): the libFuzzer harnesses; otherwise only their smoke test (tests/fuzz/smoke.sh)
add_subdirectory(interop)  # another vendor's DDS (Cyclone) reading the topics
add_subdirectory(tools)  # reference readers (node) for the files pam-ilc writes
find_package(Python3 REQUIRED COMPONENTS Interpreter)  # Tests.tiers, Bench.compile
if(PAM_BUILD_BENCHMARKS AND PAM_BENCHMARKS_IN_ALL)
  add_subdirectory(bench)
elseif(PAM_BUILD_BENCHMARKS)
  add_subdirectory(bench EXCLUDE_FROM_ALL)  # built on demand by the bench scripts (tests/bench/bench_lib.sh)
endif()

# Tests.tiers: every test carries exactly one of the labels unit, service, long (tests/tiers.py).
add_test(NAME Tests.tiers COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tiers.py ${PROJECT_BINARY_DIR})
set_tests_properties(Tests.tiers PROPERTIES LABELS unit TIMEOUT 60)
