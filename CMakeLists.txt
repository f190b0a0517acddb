cmake_minimum_required(VERSION 3.25)
project(exo VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Hard-real-time controller for power augmentation in a lower-limb exoskeleton")

# ---- options -------------------------------------------------------------------------------
# The board build has no SUNDIALS (Debian's libsundials-dev is not installable for arm64), so the
# plant model and everything that needs it sits behind EXO_BUILD_SIM.
option(EXO_BUILD_SIM "Build the SUNDIALS plant, the sim HAL and `exo sim`" ON)
option(EXO_BUILD_TESTS "Build the unit/integration/timing tests" ON)
option(EXO_BUILD_BENCH "Build the Google Benchmark executables" ON)
option(EXO_WERROR "Treat warnings as errors" OFF)
# Precompiled GoogleTest (+ Eigen) for the test executables: measured 5.0 s against 6.7 s for a
# small test TU. Not used for the libraries and apps: a GCC 12 PCH of CLI11 made a small exo TU
# take 38 s instead of 6.5 s, and one of Eigen made small library TUs slower (2.4 s vs 1.9 s).
# OFF for tools that do not understand GCC's .gch (clang-tidy with a GCC build directory).
option(EXO_PCH "Precompile the heavy third-party headers once per target" ON)
# Unity (jumbo) builds: CMake compiles up to 8 sources of a target as one TU, so the heavy headers
# (GoogleTest, Eigen, CLI11, toml++) are parsed once per batch instead of once per file. Measured
# on the 2-core CI VM in docs/ci.md. OFF for a fast edit-compile loop on one file.
option(EXO_UNITY "Unity builds (8 sources per compiler run)" ON)
if(EXO_UNITY)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()
set(EXO_SANITIZE "" CACHE STRING "Sanitizers: address,undefined | thread | empty")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

# ---- warnings and floating point -----------------------------------------------------------
# -ffp-contract=off on every architecture: GCC contracts a*b+c into FMA on aarch64 by default,
# which makes golden-value and bit-identical tests differ between x86-64 and the board.
add_library(exo_options INTERFACE)
target_compile_options(exo_options INTERFACE
  -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Wshadow -Wnon-virtual-dtor
  -ffp-contract=off $<$<BOOL:${EXO_WERROR}>:-Werror>
  # GCC 12 at -O3 reports a false -Wrestrict inside libstdc++'s std::string (GCC bug 105329)
  # and a false -Wstringop-overflow on fixed CAN frame arrays (aarch64 -O3 cross build).
  # It also reports a false -Warray-bounds in std::string's operator+ whenever a path literal
  # (EXO_SOURCE_DIR, EXO_CONFIG_DIR) fits the small-string buffer, so a clone in a short
  # directory failed to build (a known GCC 12 false positive). Real out-of-bounds accesses are what the
  # ASan+UBSan CI step (clang, which keeps its -Warray-bounds) is for.
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict -Wno-stringop-overflow -Wno-array-bounds>)
if(EXO_SANITIZE)
  target_compile_options(exo_options INTERFACE -fsanitize=${EXO_SANITIZE} -fno-omit-frame-pointer
                                               -fno-sanitize-recover=all)
  target_link_options(exo_options INTERFACE -fsanitize=${EXO_SANITIZE})
  target_compile_definitions(exo_options INTERFACE EXO_SANITIZER_BUILD=1)
endif()

# exo_pch(<target> <header>...): precompiled headers for a target when EXO_PCH is ON.
function(exo_pch target)
  if(EXO_PCH)
    target_precompile_headers(${target} PRIVATE ${ARGN})
  endif()
endfunction()

# ---- dependencies (Debian packages only; see README "Dependencies") ------------------------
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
# toml++ in its header-only mode on every target: Debian's CMake package config points at a
# wrong include prefix, and the cross sysroots have no arm build of libtomlplusplus anyway.
find_path(EXO_TOMLPP_INCLUDE toml++/toml.h PATHS /usr/include NO_CMAKE_FIND_ROOT_PATH REQUIRED)
add_library(exo_tomlpp INTERFACE)
target_include_directories(exo_tomlpp SYSTEM INTERFACE ${EXO_TOMLPP_INCLUDE})
target_compile_definitions(exo_tomlpp INTERFACE TOML_HEADER_ONLY=1 TOML_EXCEPTIONS=1)
add_library(tomlplusplus::tomlplusplus ALIAS exo_tomlpp)
find_package(CLI11 2 QUIET)
if(NOT CLI11_FOUND)
  find_path(EXO_CLI11_INCLUDE CLI/CLI.hpp PATHS /usr/include NO_CMAKE_FIND_ROOT_PATH REQUIRED)
  add_library(cli11_header INTERFACE)
  target_include_directories(cli11_header SYSTEM INTERFACE ${EXO_CLI11_INCLUDE})
  add_library(CLI11::CLI11 ALIAS cli11_header)
endif()
if(EXO_BUILD_SIM)
  find_package(SUNDIALS 6 REQUIRED COMPONENTS cvode nvecserial)
endif()

set(EXO_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(EXO_CONFIG_DIR ${CMAKE_CURRENT_SOURCE_DIR}/config)

if(EXO_BUILD_TESTS)
  enable_testing()
  include(GoogleTest)
  if(CMAKE_CROSSCOMPILING)
    # Debian ships GoogleTest sources; build them for the target (see docs/platform notes).
    add_subdirectory(/usr/src/googletest ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
    if(NOT TARGET GTest::gtest_main)
      add_library(GTest::gtest_main ALIAS gtest_main)
      add_library(GTest::gtest ALIAS gtest)
      add_library(GTest::gmock ALIAS gmock)
    endif()
  else()
    find_package(GTest REQUIRED)
  endif()
endif()
if(EXO_BUILD_BENCH AND NOT CMAKE_CROSSCOMPILING)
  find_package(benchmark REQUIRED)
else()
  set(EXO_BUILD_BENCH OFF)
endif()

# ---- layers (arrows point down: apps -> sim -> hal -> modules -> core) ---------------------
add_subdirectory(core)
add_subdirectory(modules)
add_subdirectory(hal)
if(EXO_BUILD_SIM)
  add_subdirectory(sim)
endif()
add_subdirectory(apps)
if(EXO_BUILD_TESTS OR EXO_BUILD_BENCH)
  add_subdirectory(tests)
endif()
