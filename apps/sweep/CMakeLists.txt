# skygraph_sweep (issue 12): skygraph_solve over logs x a grid of settings, run
# by our process pool, GNU parallel or a Slurm job array; results merged and
# ranked, the sweep's report.html drawn with apps/report's charts
# (docs/sweep.md). The library holds no gflags (the program's flags are in
# skygraph_sweep.cc).
add_library(skygraph_sweep
  collect.cc
  engines.cc
  process.cc
  runner.cc
  sweep_plan.cc
  sweep_report.cc
)
target_include_directories(skygraph_sweep PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(skygraph_sweep PUBLIC skygraph_core nlohmann_json::nlohmann_json PRIVATE skygraph_report_lib)
skygraph_target_options(skygraph_sweep)
skygraph_precompile(skygraph_sweep <nlohmann/json.hpp>)

add_executable(skygraph_sweep_bin skygraph_sweep.cc)
set_target_properties(skygraph_sweep_bin PROPERTIES OUTPUT_NAME skygraph_sweep RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/apps)
target_link_libraries(skygraph_sweep_bin PRIVATE skygraph_sweep skygraph_flags)
skygraph_target_options(skygraph_sweep_bin)
