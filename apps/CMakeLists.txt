find_package(nlohmann_json 3.2 REQUIRED)  # summary.json, experiment.json (Debian nlohmann-json3-dev)
# Tests read the JSON back with the same library.
set_target_properties(nlohmann_json::nlohmann_json PROPERTIES IMPORTED_GLOBAL TRUE)

# The solve pipeline (docs/architecture.md), the log reader, LiDAR marks, NLOS scoring.
add_library(skygraph_apps
  epoch_csv_output.cc
  exclusion_sweep.cc
  gpx_output.cc
  graph_solve_modes.cc
  input_faults.cc
  kml_output.cc
  lidar_marks.cc
  lidar_nlos.cc
  lidar_sky_output.cc
  listed_marks.cc
  log_reader.cc
  mode_run.cc
  mode_stats.cc
  nmea_output.cc
  nlos_score.cc
  pos_output.cc
  run_summary.cc
  sat_csv_output.cc
  snapshot_solve_mode.cc
  solution_output.cc
  solve_config.cc
  solve_mode.cc
  solve_pipeline.cc
  solve_run.cc
  track_text.cc
)
target_include_directories(skygraph_apps PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(skygraph_apps PUBLIC skygraph_core skygraph_factors skygraph_perception
                      nlohmann_json::nlohmann_json)
skygraph_target_options(skygraph_apps)
skygraph_precompile(skygraph_apps <nlohmann/json.hpp>)

# report.html (docs/report.md).
add_subdirectory(report)

# One flag registration per options struct, shared by the programs (apps/flags/).
add_library(skygraph_flags
  flags/flag_group.cc
  flags/graph_flags.cc
  flags/lidar_nlos_flags.cc
  flags/measurement_flags.cc
  flags/perception_flags.cc
  flags/program.cc
  flags/progress_flags.cc
  flags/report_flags.cc
  flags/snapshot_flags.cc
  flags/solve_flags.cc
)
target_link_libraries(skygraph_flags PUBLIC skygraph_apps skygraph_report_lib gflags glog::glog)
skygraph_target_options(skygraph_flags)
skygraph_precompile(skygraph_flags <gflags/gflags.h> <nlohmann/json.hpp>)

add_executable(skygraph_solve skygraph_solve.cc)
target_link_libraries(skygraph_solve PRIVATE skygraph_flags)
skygraph_target_options(skygraph_solve)

# report.html of a run directory (docs/report.md).
add_executable(skygraph_report skygraph_report.cc)
target_link_libraries(skygraph_report PRIVATE skygraph_flags)
skygraph_target_options(skygraph_report)

# LiDAR bus detection and NLOS marks (issue 3).
add_executable(skygraph_detect skygraph_detect.cc)
target_link_libraries(skygraph_detect PRIVATE skygraph_flags)
skygraph_target_options(skygraph_detect)

# Simulator library and programs (skygraph_simulate, skygraph_experiment).
add_subdirectory(sim)

add_library(skygraph_sim_flags flags/simulation_flags.cc)
target_link_libraries(skygraph_sim_flags PUBLIC skygraph_flags skygraph_sim)
skygraph_target_options(skygraph_sim_flags)

# ROS 1 bags and u-blox UBX into the log layout (issue 14).
add_subdirectory(import)

# Sweeps over logs x settings by a process pool, GNU parallel or Slurm (issue 12).
add_subdirectory(sweep)
