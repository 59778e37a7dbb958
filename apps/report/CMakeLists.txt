# report.html of a run (docs/report.md): the run's files read back, the
# charts as inline SVG (svg_plot.cc), the page (report.cc).
add_library(skygraph_report_lib
  report.cc
  svg_plot.cc
)
target_include_directories(skygraph_report_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(skygraph_report_lib PUBLIC skygraph_core skygraph_perception nlohmann_json::nlohmann_json)
skygraph_target_options(skygraph_report_lib)
