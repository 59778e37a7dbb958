# Benchmarks print their figures as "name: value" lines (medians of repeated runs).
add_executable(bench_solve_vs_rtklib solve_vs_rtklib.cc)
target_link_libraries(bench_solve_vs_rtklib PRIVATE benchmark::benchmark)
target_compile_definitions(bench_solve_vs_rtklib PRIVATE
  SKYGRAPH_SOLVE_BIN="$<TARGET_FILE:skygraph_solve>"
  SKYGRAPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SHARED_DATA_DIR="${SKYGRAPH_SHARED_DATA_DIR}")
add_dependencies(bench_solve_vs_rtklib skygraph_solve)
skygraph_target_options(bench_solve_vs_rtklib)

# LiDAR bus detection per scan: our pipeline, PCL clustering, the MANIFEST's PCL baseline (issue 3).
add_executable(bench_perception perception_bench.cc)
target_include_directories(bench_perception SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(bench_perception PRIVATE skygraph_perception benchmark::benchmark
  pcl_common pcl_filters pcl_kdtree pcl_search pcl_segmentation)
target_compile_definitions(bench_perception PRIVATE SHARED_DATA_DIR="${SKYGRAPH_SHARED_DATA_DIR}")
skygraph_target_options(bench_perception)

# Factor graph: per-epoch window solve time (10/30 epochs, 20 satellites) and the 1,800-epoch batch (issue 5).
add_executable(bench_window window_bench.cc)
target_link_libraries(bench_window PRIVATE skygraph_factors benchmark::benchmark)
target_include_directories(bench_window PRIVATE ${PROJECT_SOURCE_DIR})
skygraph_target_options(bench_window)

# The simulator's LiDAR per scan: the swept 2.5-D column cast against a 3-D ray cast of a frozen snapshot (issue 8).
add_executable(bench_simulator simulator_bench.cc)
target_link_libraries(bench_simulator PRIVATE skygraph_sim benchmark::benchmark)
target_compile_definitions(bench_simulator PRIVATE SKYGRAPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
skygraph_target_options(bench_simulator)
