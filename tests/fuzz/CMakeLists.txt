# libFuzzer harnesses (issue 11, item 5): the YAML config loader, the chunk assembler, and the
# message handlers of the four service cores, each behind a fake port; the profile codec and the
# MCAP reader (issue 26: the decoders of bytes read from files), and the live page's request handling
# (through a socketpair: no socket is bound), and the JSON printer of pamctl echo (CDR bytes walked
# as their IDL says). No DDS participant is
# created: the harnesses link the DDS-free cores only (pam_idl's plain types, no pam_dds).
#
#   PAM_FUZZ=OFF (the default build, gcc): only the smoke test, tests/fuzz/smoke.sh, which builds
#                these harnesses with clang in its own folder of the build tree and runs each 15 s.
#   PAM_FUZZ=ON  (clang): the harnesses, every library of the tree compiled with
#                -fsanitize=fuzzer-no-link,address,undefined. Build them with the target pam_fuzz.
#
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPAM_FUZZ=ON
#   cmake --build build-fuzz --target pam_fuzz
#   build-fuzz/tests/fuzz/fuzz_config tests/fuzz/corpus/config -max_total_time=60
#   tests/bench/fuzz_long.sh: 10 minutes of each, with their figures.
set(PAM_FUZZ_TARGETS config assembler memory plant controller monitor profile_codec mcap_reader http_request
    cdr_json)

if(NOT PAM_FUZZ)
  # fuzz_smoke.build: the clang build (about a minute on 2 cores from nothing), the fixture of one
  # test per harness, fuzz_smoke.TARGET: 15 s of it on one CPU, beside other tests (tests/fuzz/smoke.sh).
  set(smoke ${CMAKE_CURRENT_BINARY_DIR}/smoke)
  add_test(NAME fuzz_smoke.build COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/smoke.sh ${PROJECT_SOURCE_DIR} ${smoke} build)
  # (COST: ctest starts it first, so that the runs can fill the gaps of the service tests)
  set_tests_properties(fuzz_smoke.build PROPERTIES TIMEOUT 600 PROCESSORS 2 LABELS "fuzz;long" COST 1000
                                                   FIXTURES_SETUP pam_fuzz_build)
  foreach(t ${PAM_FUZZ_TARGETS})
    add_test(NAME fuzz_smoke.${t} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/smoke.sh ${PROJECT_SOURCE_DIR} ${smoke} run ${t})
    set_tests_properties(fuzz_smoke.${t} PROPERTIES TIMEOUT 120 LABELS "fuzz;service" COST 15
                                                    FIXTURES_REQUIRED pam_fuzz_build)
  endforeach()
  return()
endif()

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "PAM_FUZZ=ON needs clang (libFuzzer): CC=clang CXX=clang++ cmake ... "
                      "(Debian: apt install clang libclang-rt-14-dev)")
endif()

set(PAM_FUZZ_SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)

# Every target of the tree gets the sanitizers (and libFuzzer's coverage on the libraries); gcc's
# -Werror set is kept but not fatal under clang (its warnings differ; this build is not the gate).
target_compile_options(pam_warnings INTERFACE -Wno-error)
function(pam_fuzz_instrument dir)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(t IN LISTS targets)
    get_target_property(type ${t} TYPE)
    get_target_property(imported ${t} IMPORTED)
    if(imported OR NOT type MATCHES "^(STATIC_LIBRARY|OBJECT_LIBRARY|SHARED_LIBRARY|MODULE_LIBRARY|EXECUTABLE)$")
      continue()
    endif()
    target_compile_options(${t} PRIVATE -fsanitize=fuzzer-no-link ${PAM_FUZZ_SANITIZE})
    if(NOT type MATCHES "^(STATIC|OBJECT)_LIBRARY$")
      target_link_options(${t} PRIVATE -fsanitize=address,undefined)
    endif()
  endforeach()
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(d IN LISTS subdirs)
    if(NOT d STREQUAL CMAKE_CURRENT_SOURCE_DIR)
      pam_fuzz_instrument(${d})
    endif()
  endforeach()
endfunction()
pam_fuzz_instrument(${PROJECT_SOURCE_DIR})
# fuzz_lib.sh builds this tree as a unity build (CMAKE_UNITY_BUILD): the libraries' sources compiled
# a few at a time, which saves most of the time the headers (Eigen, spdlog, Fast CDR) cost (pam_io is
# built file by file: common/io/CMakeLists.txt).
# The generated IDL code is not what is fuzzed (plain types, the TypeObjects registered once): not
# optimized, it compiles in two thirds of the time.
target_compile_options(pam_idl PRIVATE -O0)

add_custom_target(pam_fuzz)
function(pam_fuzzer name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  add_executable(fuzz_${name} ${name}_fuzz.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${F_LIBS} spdlog::spdlog pam_warnings)
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR})
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer ${PAM_FUZZ_SANITIZE})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer ${PAM_FUZZ_SANITIZE})
  add_dependencies(pam_fuzz fuzz_${name})
endfunction()

pam_fuzzer(config LIBS pam_config)
pam_fuzzer(assembler LIBS pam_domain pam_util)
pam_fuzzer(memory LIBS pam_memory_server pam_wire pam_store)
pam_fuzzer(plant LIBS pam_plant_core pam_wire pam_config)
pam_fuzzer(controller LIBS pam_controller_core pam_wire pam_config pam_math)
pam_fuzzer(monitor LIBS pam_monitor_service pam_live_feed pam_wire pam_config)
pam_fuzzer(profile_codec LIBS pam_store)
pam_fuzzer(mcap_reader LIBS pam_io)
pam_fuzzer(http_request LIBS pam_live_server pam_live_feed)
pam_fuzzer(cdr_json LIBS pam_topic_tool)
