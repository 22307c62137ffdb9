# pam-ilc: adaptive iterative learning control for a joint driven by two antagonistic PAMs.
cmake_minimum_required(VERSION 3.22)
project(pam_ilc VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(CTest)
option(PAM_BUILD_BENCHMARKS "Define the bench programs of tests/bench (each bench script builds its own)" ON)
# Not in the default build (issue 25: 48 s of compiler time at -O3 that no test runs; Bench.compile
# compiles their sources with -fsyntax-only): `cmake --build build --target pam_benches`, or ON here.
option(PAM_BENCHMARKS_IN_ALL "Build the bench programs with everything else" OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)  # build/compile_commands.json: Bench.compile, and editors' tooling
option(PAM_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang; instruments every library with ASan/UBSan)" OFF)
# A unity build by default (issue 25): each target's sources compiled a few at a time (a test program
# as one), so the headers' inline code (Eigen, spdlog, Fast DDS, gtest) is compiled and optimised once
# per target, not once per file: a fresh build 313 s -> 264 s on 2 cores (2026-12-21, AMD EPYC VM).
# -DCMAKE_UNITY_BUILD=OFF compiles file by file (what an editor's tooling or a bisect may want).
if(NOT DEFINED CMAKE_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON CACHE BOOL "Compile each target's sources together (unity build)")
endif()

# The linker: lld when the compiler can use it (deploy/setup.sh installs it), else the system's (GNU ld).
# The 56 executables of a build link in 6.8 s instead of 17.4 s (2026-12-25, AMD EPYC VM); the
# session key memo's interposition (common/bus/session_key_cache.cpp) is exported the same way.
# -DPAM_LINKER=default keeps the system's.
set(PAM_LINKER "lld" CACHE STRING "Linker for -fuse-ld= (lld, gold, or default: the compiler's own)")
if(NOT PAM_LINKER STREQUAL "default")
  include(CheckLinkerFlag)
  check_linker_flag(CXX "-fuse-ld=${PAM_LINKER}" PAM_LINKER_WORKS_${PAM_LINKER})
  if(PAM_LINKER_WORKS_${PAM_LINKER})
    add_link_options("-fuse-ld=${PAM_LINKER}")
  else()
    message(STATUS "pam-ilc: -fuse-ld=${PAM_LINKER} does not work here: the compiler's default linker")
  endif()
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(spdlog REQUIRED)
find_package(OpenSSL REQUIRED)  # the expiry of a DDS Security identity (common/bus/security.cpp); Fast DDS uses it too

# Warnings as errors on our own code only (generated DDS code gets the compiler defaults).
add_library(pam_warnings INTERFACE)
target_compile_options(pam_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Werror)

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(services)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
