cmake_minimum_required(VERSION 3.25)
project(lidarad LANGUAGES CXX VERSION 0.1.0)

# Build options (documented in README.md, "Building").
option(LIDARAD_BUILD_TESTS "Build the GoogleTest suites under tests/" ON)
option(LIDARAD_BUILD_BENCH "Build the benchmark programs under bench/" ON)
option(LIDARAD_BUILD_MODEL "Build the LibTorch model library and the agents" ON)
option(LIDARAD_BUILD_PYTHON "Build the Python module lidarad (pybind11; needs the model library)" ON)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Warnings on everywhere, for our code only (third-party headers are SYSTEM).
set(LIDARAD_WARNINGS -Wall -Wextra)

# LIDARAD_SANITIZE (ASan + UBSan) and LIDARAD_FUZZ (libFuzzer harnesses under fuzz/), both off
include(cmake/sanitizers.cmake)

find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(ZLIB REQUIRED)  # CRC-32 of checkpoint files (apps/run_dir.cpp)
find_package(tinyxml2 QUIET)
if(NOT tinyxml2_FOUND)
  pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)
  add_library(tinyxml2::tinyxml2 ALIAS PkgConfig::TINYXML2)
endif()

# SUMO ships plain libraries and headers (no CMake package): libsumo (in process) and libtraci
# (TraCI socket client) share the headers under /usr/include/libsumo.
find_path(SUMO_INCLUDE_DIR libsumo/libsumo.h REQUIRED)
find_library(SUMO_LIBSUMO sumocpp REQUIRED)
find_library(SUMO_LIBTRACI tracicpp REQUIRED)
find_program(SUMO_BINARY sumo REQUIRED)
find_program(NETCONVERT_BINARY netconvert REQUIRED)

add_subdirectory(core)
add_subdirectory(cosim)
add_subdirectory(networks)
if(LIDARAD_BUILD_MODEL)
  find_package(Torch REQUIRED)
  add_subdirectory(model)
endif()
add_subdirectory(apps)

if(LIDARAD_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(LIDARAD_BUILD_BENCH)
  find_package(benchmark QUIET)
  add_subdirectory(bench)
endif()
if(LIDARAD_BUILD_PYTHON AND LIDARAD_BUILD_MODEL)
  add_subdirectory(python)
endif()
if(LIDARAD_FUZZ)
  add_subdirectory(fuzz)
endif()
