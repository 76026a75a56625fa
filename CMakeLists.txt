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
find_package(Pagmo REQUIRED)                # population / multi-objective optimisers (optimize/population.cpp)
find_package(muparser REQUIRED)             # expression objectives (optimize/expression.cpp)

# --- version header (stamped at build time: scripts/stamp.cmake) -------------
find_package(Git QUIET)
file(GLOB_RECURSE BIONICWEAR_MODEL_SOURCES CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/util/*.cpp ${PROJECT_SOURCE_DIR}/util/*.hpp
     ${PROJECT_SOURCE_DIR}/analytic/*.cpp ${PROJECT_SOURCE_DIR}/analytic/*.hpp
     ${PROJECT_SOURCE_DIR}/design/*.cpp ${PROJECT_SOURCE_DIR}/design/*.hpp
     ${PROJECT_SOURCE_DIR}/mesher/*.cpp ${PROJECT_SOURCE_DIR}/mesher/*.hpp
     ${PROJECT_SOURCE_DIR}/dem/*.cpp ${PROJECT_SOURCE_DIR}/dem/*.hpp
     ${PROJECT_SOURCE_DIR}/studies/chute_case.cpp ${PROJECT_SOURCE_DIR}/studies/chute_case.hpp
     ${PROJECT_SOURCE_DIR}/studies/chute_setup.cpp ${PROJECT_SOURCE_DIR}/studies/chute_setup.hpp
     ${PROJECT_SOURCE_DIR}/studies/fidelity.cpp ${PROJECT_SOURCE_DIR}/studies/fidelity.hpp
     ${PROJECT_SOURCE_DIR}/studies/chute_objective.cpp ${PROJECT_SOURCE_DIR}/studies/chute_objective.hpp
     ${PROJECT_SOURCE_DIR}/studies/operating.cpp ${PROJECT_SOURCE_DIR}/studies/operating.hpp)
list(FILTER BIONICWEAR_MODEL_SOURCES EXCLUDE REGEX "/util/(metadata|progress)\\.")
string(REPLACE ";" "\n" BIONICWEAR_MODEL_LIST "${BIONICWEAR_MODEL_SOURCES}")
file(WRITE ${PROJECT_BINARY_DIR}/generated/model_sources.txt "${BIONICWEAR_MODEL_LIST}\n")
string(TOUPPER "${CMAKE_BUILD_TYPE}" BIONICWEAR_BT)
set(BIONICWEAR_STAMP_EXTRA "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} ${CMAKE_BUILD_TYPE} ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${BIONICWEAR_BT}} native=${BIONICWEAR_NATIVE}")
set(BIONICWEAR_STAMP_ARGS -DGIT=${GIT_EXECUTABLE} -DSRC=${PROJECT_SOURCE_DIR}
    -DLIST=${PROJECT_BINARY_DIR}/generated/model_sources.txt "-DEXTRA=${BIONICWEAR_STAMP_EXTRA}"
    -DVERSION=${PROJECT_VERSION} -DOUT=${PROJECT_BINARY_DIR}/generated/bionicwear/version.hpp)
execute_process(COMMAND ${CMAKE_COMMAND} ${BIONICWEAR_STAMP_ARGS} -P ${PROJECT_SOURCE_DIR}/scripts/stamp.cmake)
add_custom_target(bionicwear_stamp
                  COMMAND ${CMAKE_COMMAND} ${BIONICWEAR_STAMP_ARGS} -P ${PROJECT_SOURCE_DIR}/scripts/stamp.cmake
                  BYPRODUCTS ${PROJECT_BINARY_DIR}/generated/bionicwear/version.hpp
                  COMMENT "provenance stamp (git revision, model hash)" VERBATIM)

# --- stage libraries ---------------------------------------------------------
add_subdirectory(util)
add_subdirectory(analytic)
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
