# Tests of the RINEX writers and the simulator (apps/sim).
skygraph_add_test(rinex_writer_test SOURCES rinex_writer_test.cc LIBS skygraph_core skygraph_sim)
skygraph_add_test(scenario_test SOURCES scenario_test.cc LIBS skygraph_sim)
skygraph_add_test(lidar_test SOURCES lidar_test.cc LIBS skygraph_sim)
skygraph_add_test(family_test SOURCES family_test.cc LIBS skygraph_sim)
skygraph_add_test(simulator_test SOURCES simulator_test.cc LIBS skygraph_sim skygraph_core)
skygraph_add_test(open_sky_test SOURCES open_sky_test.cc LIBS skygraph_sim skygraph_apps)
# The simulated scans through perception/ (BusDetector).
skygraph_add_test(sim_perception_test SOURCES sim_perception_test.cc LIBS skygraph_sim skygraph_perception)
# The Monte-Carlo experiment over the random family.
skygraph_add_test(montecarlo_test SOURCES montecarlo_test.cc LIBS skygraph_montecarlo)
# The experiment program end to end.
skygraph_add_test(experiment_test SOURCES experiment_test.cc LIBS nlohmann_json::nlohmann_json)
add_dependencies(experiment_test skygraph_experiment)
