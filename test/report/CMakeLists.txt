# report.html and the track formats (issue 11).
find_package(PNG REQUIRED)  # the browser test decodes Chromium's screenshot (Debian libpng-dev)
skygraph_add_test(report_test SOURCES report_test.cc LIBS nlohmann_json::nlohmann_json PNG::PNG)
add_dependencies(report_test skygraph_experiment skygraph_report)
# gpsbabel reads the NMEA, KML and GPX files back.
skygraph_add_test(track_formats_test SOURCES track_formats_test.cc LIBS skygraph_sim skygraph_apps)
# The charts' axes (apps/report/svg_plot.cc).
skygraph_add_test(svg_plot_test SOURCES svg_plot_test.cc LIBS skygraph_report_lib)
