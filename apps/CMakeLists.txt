add_library(skygraph_apps
  lidar_nlos.cc
  log_reader.cc
  nlos_score.cc
  solve_pipeline.cc
)
target_include_directories(skygraph_apps PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(skygraph_apps PUBLIC skygraph_core skygraph_factors skygraph_perception)
skygraph_target_options(skygraph_apps)

add_executable(skygraph_solve skygraph_solve.cc)
target_link_libraries(skygraph_solve PRIVATE skygraph_apps gflags glog::glog)
skygraph_target_options(skygraph_solve)

# Simulator library and programs (skygraph_simulate, skygraph_experiment).
add_subdirectory(sim)

# LiDAR bus detection and NLOS marks (issue 3).
add_executable(skygraph_detect skygraph_detect.cc)
target_link_libraries(skygraph_detect PRIVATE skygraph_apps skygraph_perception gflags glog::glog)
skygraph_target_options(skygraph_detect)

# ROS 1 bags and u-blox UBX into the log layout (issue 14).
add_subdirectory(import)
