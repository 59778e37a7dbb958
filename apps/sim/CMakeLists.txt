# The simulator library (docs/simulator.md) and its programs. It writes its
# scans with perception's PCD writer (one writer in the project).
add_library(skygraph_sim
  constellation.cc
  family.cc
  lidar.cc
  scenario.cc
  scene.cc
  simulator.cc
)
target_include_directories(skygraph_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(skygraph_sim PUBLIC skygraph_core skygraph_perception Eigen3::Eigen glog::glog)
skygraph_target_options(skygraph_sim)
skygraph_precompile(skygraph_sim)

add_executable(skygraph_simulate ${PROJECT_SOURCE_DIR}/apps/skygraph_simulate.cc)
target_link_libraries(skygraph_simulate PRIVATE skygraph_sim_flags)
set_target_properties(skygraph_simulate PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/apps)
target_compile_definitions(skygraph_simulate PRIVATE SKYGRAPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
skygraph_target_options(skygraph_simulate)

# The Monte-Carlo experiment over the random scene family (simulator + solve
# pipeline + perception): its own small library, used by skygraph_experiment.
add_library(skygraph_montecarlo ${PROJECT_SOURCE_DIR}/apps/montecarlo.cc)
target_include_directories(skygraph_montecarlo PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(skygraph_montecarlo PUBLIC skygraph_sim skygraph_apps)
skygraph_target_options(skygraph_montecarlo)

add_executable(skygraph_experiment ${PROJECT_SOURCE_DIR}/apps/skygraph_experiment.cc)
target_link_libraries(skygraph_experiment PRIVATE skygraph_sim_flags skygraph_montecarlo)
set_target_properties(skygraph_experiment PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/apps)
target_compile_definitions(skygraph_experiment PRIVATE SKYGRAPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
skygraph_target_options(skygraph_experiment)
