# Ceres cost functors and the factor-graph solvers (docs/factor_graph.md).
add_library(skygraph_factors
  graph_options.cc
  graph_solver.cc
  marginal_prior_factor.cc
)
target_include_directories(skygraph_factors PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(skygraph_factors PUBLIC skygraph_core Ceres::ceres)
skygraph_target_options(skygraph_factors)
skygraph_precompile(skygraph_factors <ceres/ceres.h>)
