cmake_minimum_required(VERSION 3.25)
project(rimud VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(RIMUD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
set(RIMUD_SANITIZE_HARNESS_OPT -O0 CACHE STRING
    "Under the sanitizers, the optimisation of the test harness outside the GoogleTest executables (empty: the flavour's)")
option(RIMUD_BUILD_TESTS "Build the GoogleTest suites" ON)
option(RIMUD_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(RIMUD_TEST_UNITY_BUILD "Compile each GoogleTest executable's sources in batches of 8 (CMake unity builds): a file's namespace-scope names must differ from its executable's other files' (docs/performance.md \"CI time\")" ON)

# Warnings apply to our targets only (through rimud_warnings), never to Eigen or Asio headers.
add_library(rimud_warnings INTERFACE)
target_compile_options(rimud_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Wshadow -Wnon-virtual-dtor
  -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wdouble-promotion)

if(RIMUD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)

# Eigen's own asserts stay on in Debug; in release they cost the hot path nothing we need.
add_compile_definitions($<$<CONFIG:Release>:EIGEN_NO_DEBUG>)

include(GNUInstallDirs)
include(cmake/RimudHelpers.cmake)

add_subdirectory(fdi)
add_subdirectory(drivers)
add_subdirectory(replay)
add_subdirectory(daemon)
add_subdirectory(tools)
add_subdirectory(systemd)
add_subdirectory(schema)
add_subdirectory(man)
add_subdirectory(completion)

# The command lines at -O0 under the sanitizers (cmake/RimudHelpers.cmake).
rimud_sanitizer_cold_units(rimu_daemon_app=daemon/app/command_line.cpp rimuctl=tools/rimuctl/main.cpp
  rimu_sim=tools/sim/command_line.cpp rimu_mc=tools/mc/command_line.cpp rimu-cal=tools/cal/main.cpp
  rimu-align=tools/align/main.cpp)

if(RIMUD_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
  # Under the sanitizers the test harness outside the GoogleTest executables compiles at
  # RIMUD_SANITIZE_HARNESS_OPT (cmake/RimudHelpers.cmake).
  rimud_sanitizer_test_harness(tests "${RIMUD_SANITIZE_HARNESS_OPT}")
endif()

if(RIMUD_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
