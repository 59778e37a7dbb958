# Fuzz targets of the readers (docs/robustness.md, "Fuzzing"). One source
# per target, fuzz_<name>.cc, with its corpus folder fuzz_<name>/ (seeds the
# project wrote and the regression inputs of every fault found).
#   SKYGRAPH_FUZZ=ON (clang): one libFuzzer executable fuzz_<name> per target
#     (ASan + UBSan), and the target fuzz_all that builds them all; with
#     SKYGRAPH_BUILD_TESTS=ON too, a ctest fuzz_replay_<name> per target.
#   Otherwise (with the tests): fuzz_regression_test replays every committed
#     input through every target's entry with the normal compiler.
set(SKYGRAPH_FUZZ_TARGETS
  rinex_obs rinex_nav sp3 rinex_clock pcd
  lidar_index pose truth los_marks rig_flags rtklib_pos
  scenario pipeline)
set(SKYGRAPH_FUZZ_LIBS skygraph_apps skygraph_sim)

if(SKYGRAPH_FUZZ)
  add_custom_target(fuzz_all)
  foreach(name ${SKYGRAPH_FUZZ_TARGETS})
    add_executable(fuzz_${name} fuzz_${name}.cc fuzz_util.cc)
    target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_definitions(fuzz_${name} PRIVATE SKYGRAPH_LIBFUZZER
                               SKYGRAPH_SHARED_DATA_DIR="${SKYGRAPH_SHARED_DATA_DIR}")
    target_link_libraries(fuzz_${name} PRIVATE ${SKYGRAPH_FUZZ_LIBS})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    skygraph_target_options(fuzz_${name})
    add_dependencies(fuzz_all fuzz_${name})
    # With the tests on as well (scripts/sanitize.sh --fuzz): ctest replays
    # the committed inputs through the instrumented target.
    if(SKYGRAPH_BUILD_TESTS AND (NOT name STREQUAL "pipeline" OR EXISTS "${SKYGRAPH_SHARED_DATA_DIR}/gnss"))
      add_test(NAME fuzz_replay_${name} COMMAND fuzz_${name} -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name})
    endif()
  endforeach()
else()
  set(sources fuzz_regression_test.cc fuzz_util.cc)
  foreach(name ${SKYGRAPH_FUZZ_TARGETS})
    list(APPEND sources fuzz_${name}.cc)
  endforeach()
  # Its own precompiled header: one more definition than the other tests.
  skygraph_add_test(fuzz_regression_test NO_PCH SOURCES ${sources} LIBS ${SKYGRAPH_FUZZ_LIBS})
  skygraph_precompile(fuzz_regression_test <gtest/gtest.h>)
  target_compile_definitions(fuzz_regression_test PRIVATE SKYGRAPH_SHARED_DATA_DIR="${SKYGRAPH_SHARED_DATA_DIR}")
endif()
