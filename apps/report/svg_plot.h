// The report's charts as inline SVG (docs/report.md says why there is no
// plotting library): one x-y chart type with axes, ticks, units, a legend,
// shaded x-intervals, lines, steps, points, polygons, ellipses and cells,
// and the skyplot (paper Fig. 3 and 5), which skygraph_detect draws too.
// Text stays text (<text>), so a browser scales it and a test can read it.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace skygraph::report {

// & < > " as entities: text for SVG and HTML (report.h's HtmlEscape is this).
std::string XmlEscape(const std::string& text);

struct Series {
  enum class Style { kLine, kStep, kPoints };
  std::string name;   // legend ("" : not listed)
  std::string color;  // CSS colour
  Style style = Style::kLine;
  std::vector<double> x, y;  // NaN y breaks a line
  double width = 1.6;        // line width or point radius, px
  bool dashed = false;
  double opacity = 0.7;      // points: fill opacity (light points behind: 0.25)
  std::string svg_class{};   // class of the series' <g> (points) or <path> ("": none)
  bool data_values = false;  // points: data-x / data-y with the values (%.6g), for a test or a script
  std::vector<std::string> titles{};  // points: a tooltip per point ("" or absent: none)
};

struct Polygon {  // closed, unfilled, in data units
  std::vector<Eigen::Vector2d> corners;
  std::string stroke;
  bool dashed = false;
};

struct Ellipse {  // the 1-sigma ellipse of a 2x2 covariance, data units
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  Eigen::Matrix2d cov = Eigen::Matrix2d::Identity();
  std::string color;
  bool dashed = false;
};

struct Cell {  // a filled square of side `size` centred at (x, y), data units
  double x = 0.0, y = 0.0;
  std::string color;
};

struct LegendEntry {
  std::string name, color;
  bool filled = false;  // a filled square (areas) rather than a line
  bool dashed = false;
};

struct XyChart {
  std::string title;
  std::string x_label, y_label;  // with their units: "time since start (s)"
  int width_px = 1200, height_px = 260;
  std::vector<Series> series;
  std::vector<Polygon> polygons;
  std::vector<Ellipse> ellipses;
  std::vector<Cell> cells;
  double cell_size = 0.25;
  std::vector<std::pair<double, double>> shaded;  // x intervals drawn behind everything
  std::string shaded_color = "#fbdcd9";
  std::string shaded_label;                        // legend of the shading ("" : none)
  std::vector<LegendEntry> extra_legend;           // e.g. polygon kinds
  std::optional<double> x_min, x_max, y_min, y_max;  // fixed limits (else from the data)
  bool equal_aspect = false;                       // 1 unit x = 1 unit y (maps, ENU)
  // The x ticks at these positions with these labels instead of numbers at
  // 1-2-5 steps: categories (a flag's names, evenly spaced at 0, 1, 2, ...).
  std::vector<std::pair<double, std::string>> x_categories;
};

std::string RenderXyChart(const XyChart& chart);

// "Nice" tick values covering [lo, hi]: about `count` steps of 1, 2 or 5 x 10^k.
std::vector<double> NiceTicks(double lo, double hi, int count);

struct SkySat {
  std::string id;
  double azimuth_deg = 0.0, elevation_deg = 0.0;
  std::string state;  // "los", "nlos", "near_boundary", other: unknown
  std::string tooltip;
};
struct Skyplot {
  std::string title;
  std::vector<SkySat> sats;
  std::vector<std::vector<std::pair<double, double>>> edges;  // per bus: (azimuth_deg, elevation_deg) of its top edge
  int size_px = 420;
};
// North up, azimuth clockwise, rings every 30 deg of elevation; each bus's
// top edge filled down to the horizon; satellites coloured by state
// (green LOS, red NLOS: excluded by the *_ne modes, orange near boundary).
std::string RenderSkyplot(const Skyplot& plot);

}  // namespace skygraph::report
