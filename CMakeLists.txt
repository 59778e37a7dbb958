cmake_minimum_required(VERSION 3.18)
# C is enabled because Debian's PCL/VTK CMake config needs it.
project(skygraph VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# SKYGRAPH_FUZZ: the libFuzzer targets of test/fuzz (clang only, e.g.
# CC=clang-14 CXX=clang++-14; scripts/fuzz_build.sh). SKYGRAPH_SANITIZE: every
# target with AddressSanitizer + UndefinedBehaviorSanitizer (scripts/sanitize.sh).
# docs/robustness.md describes both.
option(SKYGRAPH_FUZZ "Build the libFuzzer targets fuzz_<reader> (clang; ASan + UBSan)" OFF)
option(SKYGRAPH_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
if(SKYGRAPH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SKYGRAPH_FUZZ=ON needs clang (CC=clang-14 CXX=clang++-14), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  set(skygraph_default_tests OFF)  # the fuzz build holds the fuzz targets only
else()
  set(skygraph_default_tests ON)
endif()
option(SKYGRAPH_BUILD_TESTS "Build the unit tests" ${skygraph_default_tests})
option(SKYGRAPH_BUILD_BENCH "Build the benchmarks" ${skygraph_default_tests})

# C++17 and warnings as errors on our own targets only (STYLE.md section 8);
# the sanitizers of SKYGRAPH_FUZZ / SKYGRAPH_SANITIZE on the same targets.
function(skygraph_target_options target)
  target_compile_features(${target} PUBLIC cxx_std_17)
  set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror)
  if(SKYGRAPH_FUZZ OR SKYGRAPH_SANITIZE)
    set(sanitizers -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
    if(SKYGRAPH_FUZZ)
      # No -g here: the build type says how much debug information (-g1 line
      # tables in scripts/sanitize.sh --fuzz, -g in scripts/fuzz_build.sh's
      # RelWithDebInfo); a -g here made CI's build full DWARF (+77 % compile
      # time measured on core/rinex_obs.cc).
      target_compile_options(${target} PRIVATE ${sanitizers} -fsanitize=fuzzer-no-link)
    else()
      target_compile_options(${target} PRIVATE ${sanitizers})
    endif()
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()

# SKYGRAPH_PCH: each library with several translation units, and the tests
# together, precompile the headers most of their files parse (the standard
# library, Eigen, glog; Ceres, gtest, nlohmann::json where used): parsing them
# was about a third of the compile time (docs/robustness.md, "CI"). A file
# still includes what it uses; SKYGRAPH_PCH=OFF builds without and checks it.
option(SKYGRAPH_PCH "Precompiled headers for the libraries and the tests" ON)
set(SKYGRAPH_PCH_STD <algorithm> <cmath> <cstdio> <cstdlib> <fstream> <map> <memory> <set> <sstream> <string>
    <vector>)
function(skygraph_precompile target)
  if(SKYGRAPH_PCH)
    target_precompile_headers(${target} PRIVATE ${SKYGRAPH_PCH_STD} <Eigen/Dense> <glog/logging.h> ${ARGN})
  endif()
endfunction()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(glog REQUIRED)
find_package(gflags REQUIRED)
find_package(ZLIB REQUIRED)
find_package(liblzf CONFIG REQUIRED)  # LZF of PCD binary_compressed (Debian liblzf-dev)
find_package(Ceres REQUIRED)
find_package(PCL 1.10 REQUIRED COMPONENTS common io kdtree search filters segmentation sample_consensus)

# Real public data beside the repository (../shared/data); tests that need it
# skip with a message when it is absent.
get_filename_component(SKYGRAPH_SHARED_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" ABSOLUTE)
set(SKYGRAPH_SHARED_DATA_DIR "${SKYGRAPH_SHARED_DATA_DIR}" CACHE PATH "Directory of the shared public data sets")

add_subdirectory(core)
add_subdirectory(factors)
add_subdirectory(perception)
add_subdirectory(apps)

if(SKYGRAPH_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(test)
endif()
if(SKYGRAPH_FUZZ)
  add_subdirectory(test/fuzz)
endif()
if(SKYGRAPH_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
