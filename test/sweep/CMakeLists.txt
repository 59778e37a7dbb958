# Tests of skygraph_sweep (issue 12): the plan, the runs and the local
# engine, --collect, the sweep's report.html, and the program through each
# engine (GNU parallel, a local Slurm cluster). They run the programs as built.
set(SWEEP_PROGRAMS skygraph_solve skygraph_simulate skygraph_sweep_bin)
skygraph_add_test(sweep_plan_test SOURCES sweep_plan_test.cc LIBS skygraph_sweep)
skygraph_add_test(sweep_runner_test SOURCES runner_test.cc LIBS skygraph_sweep)
skygraph_add_test(sweep_collect_test SOURCES collect_test.cc LIBS skygraph_sweep)
skygraph_add_test(sweep_report_test SOURCES sweep_report_test.cc LIBS skygraph_sweep)
skygraph_add_test(sweep_engines_test SOURCES engines_test.cc LIBS nlohmann_json::nlohmann_json)
foreach(t sweep_plan_test sweep_runner_test sweep_collect_test sweep_report_test sweep_engines_test)
  add_dependencies(${t} ${SWEEP_PROGRAMS})
endforeach()
