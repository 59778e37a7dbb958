include(GoogleTest)

add_library(skygraph_test_support INTERFACE)
target_include_directories(skygraph_test_support INTERFACE ${PROJECT_SOURCE_DIR})
target_compile_definitions(skygraph_test_support INTERFACE
  TEST_DATA_DIR="${SKYGRAPH_SHARED_DATA_DIR}"
  SKYGRAPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SKYGRAPH_BINARY_DIR="${PROJECT_BINARY_DIR}")
# glog and Eigen for every test (most reach them through the libraries): the
# same definitions in every test, so that they share one precompiled header.
target_link_libraries(skygraph_test_support INTERFACE GTest::gtest GTest::gtest_main glog::glog Eigen3::Eigen)

# The tests' precompiled header (SKYGRAPH_PCH), built once and reused by every
# test program: its own target with the tests' flags.
if(SKYGRAPH_PCH)
  add_executable(skygraph_test_pch pch_carrier.cc)  # an executable as the tests (same -fPIE)
  target_link_libraries(skygraph_test_pch PRIVATE skygraph_test_support nlohmann_json::nlohmann_json)
  skygraph_target_options(skygraph_test_pch)
  skygraph_precompile(skygraph_test_pch <Eigen/Geometry> <gtest/gtest.h> <nlohmann/json.hpp>)
endif()

# One test executable per module (STYLE.md section 7). Each executable gets
# its own temporary folder inside the build tree (googletest's TempDir()
# reads TEST_TMPDIR): two build trees, or two test programs, never share
# files under /tmp.
function(skygraph_add_test name)
  cmake_parse_arguments(ARG "NO_PCH" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE skygraph_test_support ${ARG_LIBS})
  skygraph_target_options(${name})
  if(SKYGRAPH_PCH AND NOT ARG_NO_PCH)
    target_precompile_headers(${name} REUSE_FROM skygraph_test_pch)
  endif()
  set(tmp "${PROJECT_BINARY_DIR}/test_tmp/${name}")
  file(MAKE_DIRECTORY "${tmp}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ENVIRONMENT "TEST_TMPDIR=${tmp}/")
endfunction()

skygraph_add_test(gps_time_test SOURCES core/gps_time_test.cc LIBS skygraph_core)
skygraph_add_test(fixed_width_test SOURCES core/fixed_width_test.cc LIBS skygraph_core)
skygraph_add_test(file_util_test SOURCES core/file_util_test.cc LIBS skygraph_core)
skygraph_add_test(line_reader_test SOURCES core/line_reader_test.cc LIBS skygraph_core)
skygraph_add_test(geodesy_test SOURCES core/geodesy_test.cc LIBS skygraph_core)
skygraph_add_test(rinex_obs_test SOURCES core/rinex_obs_test.cc LIBS skygraph_core)
skygraph_add_test(rinex_nav_test SOURCES core/rinex_nav_test.cc LIBS skygraph_core)
skygraph_add_test(sp3_test SOURCES core/sp3_test.cc LIBS skygraph_core)
skygraph_add_test(ephemeris_test SOURCES core/ephemeris_test.cc LIBS skygraph_core)
skygraph_add_test(orbit_vs_sp3_test SOURCES core/orbit_vs_sp3_test.cc LIBS skygraph_core)
skygraph_add_test(atmosphere_test SOURCES core/atmosphere_test.cc LIBS skygraph_core)
skygraph_add_test(measurement_test SOURCES core/measurement_test.cc LIBS skygraph_core)
skygraph_add_test(weighting_test SOURCES core/weighting_test.cc LIBS skygraph_core)
skygraph_add_test(snapshot_solver_test SOURCES core/snapshot_solver_test.cc LIBS skygraph_core)
skygraph_add_test(consistency_test SOURCES core/consistency_test.cc LIBS skygraph_core)
skygraph_add_test(solution_io_test SOURCES core/solution_io_test.cc LIBS skygraph_core)
skygraph_add_test(progress_test SOURCES core/progress_test.cc LIBS skygraph_core)
add_dependencies(progress_test skygraph_simulate)
skygraph_add_test(text_format_test SOURCES core/text_format_test.cc LIBS skygraph_core)
skygraph_add_test(rtklib_parity_test SOURCES apps/rtklib_parity_test.cc LIBS skygraph_core skygraph_apps)
skygraph_add_test(log_reader_test SOURCES apps/log_reader_test.cc LIBS skygraph_apps)
skygraph_add_test(solve_pipeline_test SOURCES apps/solve_pipeline_test.cc LIBS skygraph_apps)
skygraph_add_test(nlos_score_test SOURCES apps/nlos_score_test.cc LIBS skygraph_apps)
skygraph_add_test(flags_test SOURCES apps/flags_test.cc LIBS skygraph_sim_flags)
# The programs as a user runs them (exit status, --help, config/ files).
skygraph_add_test(programs_test SOURCES apps/programs_test.cc LIBS nlohmann_json::nlohmann_json)
add_dependencies(programs_test skygraph_solve skygraph_detect skygraph_experiment skygraph_simulate)
# Two runs of skygraph_solve / skygraph_simulate give byte-identical outputs (docs/robustness.md).
skygraph_add_test(determinism_test SOURCES apps/determinism_test.cc LIBS)
add_dependencies(determinism_test skygraph_solve skygraph_simulate)
# The catalogue of faults: skygraph_solve on broken simulated logs (docs/robustness.md).
skygraph_add_test(faults_test SOURCES apps/faults_test.cc LIBS nlohmann_json::nlohmann_json)
add_dependencies(faults_test skygraph_solve skygraph_simulate)
# A long log gives each epoch what a shorter one does (docs/sweep.md, "A day-long log").
skygraph_add_test(long_log_test SOURCES apps/long_log_test.cc LIBS nlohmann_json::nlohmann_json)
add_dependencies(long_log_test skygraph_solve skygraph_simulate)

# scripts/truth_residuals.py against a simulated log's known delays (docs/factor_graph.md).
skygraph_add_test(truth_residuals_test SOURCES apps/truth_residuals_test.cc LIBS skygraph_core)
add_dependencies(truth_residuals_test skygraph_solve skygraph_simulate)

add_subdirectory(factors)
add_subdirectory(perception)
add_subdirectory(sim)
add_subdirectory(import)
add_subdirectory(report)
add_subdirectory(sweep)
if(NOT SKYGRAPH_FUZZ)
  add_subdirectory(fuzz)  # fuzz_regression_test
endif()
