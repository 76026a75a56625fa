cmake_minimum_required(VERSION 3.20)
project(bionicwear VERSION 0.1.0 LANGUAGES CXX)

# ---------------------------------------------------------------------------
# bionicwear — bionic surface design optimiser for bulk-solids chutes.
# One library target per stage folder (design -> mesher -> dem -> optimize)
# plus the CLI in studies/cli.  See ../shared/DESIGN.md and README.md.
# ---------------------------------------------------------------------------

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(BIONICWEAR_BUILD_TESTS "Build the GoogleTest suite" ON)
option(BIONICWEAR_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ON)
option(BIONICWEAR_NATIVE "Compile with -march=native" OFF)

# Warnings for our own targets only (CGAL/OpenVDB headers are SYSTEM).
add_library(bionicwear_warnings INTERFACE)
target_compile_options(bionicwear_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(BIONICWEAR_NATIVE)
  target_compile_options(bionicwear_warnings INTERFACE -march=native)
endif()

# --- dependencies (Debian 12 packages, see scripts/install-deps.sh) --------
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(NLopt REQUIRED CONFIG)
find_package(MPI REQUIRED COMPONENTS CXX)
find_package(TBB REQUIRED CONFIG)           # before OpenVDB's own FindTBB
find_package(CGAL REQUIRED)
find_package(OpenVDB REQUIRED)

# --- version header ---------------------------------------------------------
find_package(Git QUIET)
set(BIONICWEAR_GIT "unknown")
if(GIT_FOUND AND EXISTS "${PROJECT_SOURCE_DIR}/.git")
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --tags
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE BIONICWEAR_GIT OUTPUT_STRIP_TRAILING_WHITESPACE
                  ERROR_QUIET)
endif()
configure_file(design/util/version.hpp.in ${PROJECT_BINARY_DIR}/generated/bionicwear/version.hpp @ONLY)

# --- stage libraries ---------------------------------------------------------
add_subdirectory(design)
add_subdirectory(mesher)
add_subdirectory(dem)
add_subdirectory(optimize)
add_subdirectory(studies)

if(BIONICWEAR_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
