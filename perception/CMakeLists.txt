# skygraph_perception: LiDAR bus detection and the NLOS decision (issue 3).
# Uses core, PCL and Eigen only. PCL's headers are SYSTEM includes so that
# -Werror does not trip on their warnings.
add_library(skygraph_perception
  bus_classifier.cc
  bus_detector.cc
  clustering.cc
  deskew.cc
  oriented_box.cc
  rig.cc
  scan_io.cc
  segmentation.cc
  sensor_model.cc
  skyplot.cc
  tracker.cc
  visibility.cc
)
target_include_directories(skygraph_perception PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(skygraph_perception SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(skygraph_perception PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(skygraph_perception
  PUBLIC skygraph_core Eigen3::Eigen
  PRIVATE pcl_common pcl_kdtree pcl_search liblzf::liblzf)
skygraph_target_options(skygraph_perception)
skygraph_precompile(skygraph_perception)
