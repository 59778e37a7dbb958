add_library(skygraph_core
  atmosphere.cc
  consistency.cc
  ephemeris.cc
  file_util.cc
  fixed_width.cc
  geodesy.cc
  gps_time.cc
  line_reader.cc
  measurement.cc
  observation.cc
  progress.cc
  rinex_nav.cc
  rinex_obs.cc
  rinex_writer.cc
  sat_id.cc
  snapshot_solver.cc
  solution_io.cc
  sp3.cc
  weighting.cc
)
target_include_directories(skygraph_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(skygraph_core PUBLIC Eigen3::Eigen glog::glog PRIVATE ZLIB::ZLIB)
skygraph_target_options(skygraph_core)
skygraph_precompile(skygraph_core)
