#include "apps/report/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/Eigenvalues>

namespace skygraph::report {

std::string XmlEscape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '&') out += "&amp;";
    else if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f", v);
  return buf;
}

// A tick label: as few decimals as the step needs.
std::string TickText(double v, double step) {
  int decimals = 0;
  while (decimals < 6 && std::fabs(step * std::pow(10.0, decimals) - std::round(step * std::pow(10.0, decimals))) > 1e-6) {
    ++decimals;
  }
  if (std::fabs(v) < step * 1e-9) v = 0.0;
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool valid() const { return lo <= hi; }
};

// Half axes and angle (radians, from +x) of the 1-sigma ellipse of cov.
void EllipseAxes(const Eigen::Matrix2d& cov, double* a, double* b, double* angle) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
  const Eigen::Vector2d ev = es.eigenvalues().cwiseMax(0.0);
  *a = std::sqrt(ev(1));
  *b = std::sqrt(ev(0));
  const Eigen::Vector2d major = es.eigenvectors().col(1);
  *angle = std::atan2(major.y(), major.x());
}

}  // namespace

std::vector<double> NiceTicks(double lo, double hi, int count) {
  std::vector<double> ticks;
  if (!(hi > lo) || count < 1) return {lo};
  const double raw = (hi - lo) / count;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  for (double t = std::ceil(lo / step - 1e-9) * step; t <= hi + step * 1e-9; t += step) ticks.push_back(t);
  // A short axis (a low panel) can hold one tick of that step: a finer step then.
  if (ticks.size() < 2 && count < 64) return NiceTicks(lo, hi, count * 2);
  return ticks;
}

std::string RenderXyChart(const XyChart& c) {
  // The legend: rows above the plot area, wrapped at the chart's width.
  std::vector<LegendEntry> legend;
  if (!c.shaded_label.empty() && !c.shaded.empty()) legend.push_back({c.shaded_label, c.shaded_color, true});
  for (const Series& s : c.series) {
    if (!s.name.empty()) legend.push_back({s.name, s.color, s.style == Series::Style::kPoints, s.dashed});
  }
  for (const LegendEntry& e : c.extra_legend) legend.push_back(e);
  std::vector<std::pair<double, int>> legend_at;  // x and row of each entry
  {
    double lx = 72;
    int row = 0;
    for (const LegendEntry& e : legend) {
      const double w = 34 + 7.2 * e.name.size();
      if (lx + w > c.width_px - 24 && lx > 72) {
        lx = 72;
        ++row;
      }
      legend_at.emplace_back(lx, row);
      lx += w;
    }
  }
  const int legend_rows = legend_at.empty() ? 1 : legend_at.back().second + 1;
  const double left = 72, right = 24, top = (c.title.empty() ? 30 : 50) + 20.0 * (legend_rows - 1),
               bottom = c.x_label.empty() ? 26 : 48;
  const double pw = c.width_px - left - right, ph = c.height_px - top - bottom;
  Range xr, yr;
  for (const Series& s : c.series) {
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      xr.Add(s.x[i]);
      yr.Add(s.y[i]);
    }
  }
  for (const Polygon& p : c.polygons) {
    for (const auto& q : p.corners) {
      xr.Add(q.x());
      yr.Add(q.y());
    }
  }
  for (const Ellipse& e : c.ellipses) {
    double a, b, angle;
    EllipseAxes(e.cov, &a, &b, &angle);
    xr.Add(e.center.x() - a);
    xr.Add(e.center.x() + a);
    yr.Add(e.center.y() - a);
    yr.Add(e.center.y() + a);
  }
  for (const Cell& cell : c.cells) {
    xr.Add(cell.x);
    yr.Add(cell.y);
  }
  for (const auto& [a, b] : c.shaded) {
    xr.Add(a);
    xr.Add(b);
  }
  if (!xr.valid()) xr.lo = 0, xr.hi = 1;
  if (!yr.valid()) yr.lo = 0, yr.hi = 1;
  double x0 = c.x_min.value_or(xr.lo), x1 = c.x_max.value_or(xr.hi);
  double y0 = c.y_min.value_or(yr.lo), y1 = c.y_max.value_or(yr.hi);
  const double pad = 0.06 * std::max(y1 - y0, 1e-9);  // a margin where the limits are not given
  if (!c.y_min) y0 = (yr.lo >= 0 && y0 - pad < 0) ? 0.0 : y0 - pad;
  if (!c.y_max) y1 += pad;
  if (x1 <= x0) x1 = x0 + 1;
  if (y1 <= y0) y1 = y0 + 1;
  if (c.equal_aspect) {  // grow the tighter axis so that a metre is as long either way
    const double sx = (x1 - x0) / pw, sy = (y1 - y0) / ph;
    if (sx > sy) {
      const double mid = 0.5 * (y0 + y1), half = 0.5 * sx * ph;
      y0 = mid - half, y1 = mid + half;
    } else {
      const double mid = 0.5 * (x0 + x1), half = 0.5 * sy * pw;
      x0 = mid - half, x1 = mid + half;
    }
  }
  const auto X = [&](double x) { return left + (x - x0) / (x1 - x0) * pw; };
  const auto Y = [&](double y) { return top + ph - (y - y0) / (y1 - y0) * ph; };

  std::string o;
  char buf[512];
  std::snprintf(buf, sizeof(buf),
                "<svg class=\"chart\" xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 %d %d\" width=\"%d\" "
                "height=\"%d\" font-family=\"sans-serif\" font-size=\"13\">\n",
                c.width_px, c.height_px, c.width_px, c.height_px);
  o += buf;
  o += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  if (!c.title.empty()) {
    o += "<text x=\"" + Num(left) + "\" y=\"20\" font-size=\"15\" font-weight=\"bold\">" + XmlEscape(c.title) + "</text>\n";
  }
  for (size_t i = 0; i < legend.size(); ++i) {
    const LegendEntry& e = legend[i];
    const double lx = legend_at[i].first, ly = (c.title.empty() ? 18 : 38) + 20.0 * legend_at[i].second;
    if (e.filled) {
      o += "<rect x=\"" + Num(lx) + "\" y=\"" + Num(ly - 9) + "\" width=\"12\" height=\"12\" fill=\"" + e.color +
           "\"/>\n";
    } else {
      o += "<line x1=\"" + Num(lx) + "\" y1=\"" + Num(ly - 3) + "\" x2=\"" + Num(lx + 18) + "\" y2=\"" + Num(ly - 3) +
           "\" stroke=\"" + e.color + "\" stroke-width=\"3\"" + (e.dashed ? " stroke-dasharray=\"5,3\"" : "") + "/>\n";
    }
    o += "<text x=\"" + Num(lx + 22) + "\" y=\"" + Num(ly + 2) + "\">" + XmlEscape(e.name) + "</text>\n";
  }
  // Plot area, clipped.
  static int clip_counter = 0;
  const std::string clip = "clip" + std::to_string(++clip_counter);
  o += "<defs><clipPath id=\"" + clip + "\"><rect x=\"" + Num(left) + "\" y=\"" + Num(top) + "\" width=\"" + Num(pw) +
       "\" height=\"" + Num(ph) + "\"/></clipPath></defs>\n";
  o += "<g clip-path=\"url(#" + clip + ")\">\n";
  for (const auto& [a, b] : c.shaded) {
    const double xa = X(a), xb = X(b);
    o += "<rect x=\"" + Num(xa) + "\" y=\"" + Num(top) + "\" width=\"" + Num(std::max(xb - xa, 1.0)) + "\" height=\"" +
         Num(ph) + "\" fill=\"" + c.shaded_color + "\"/>\n";
  }
  // Grid and ticks.
  std::vector<double> xt;
  if (c.x_categories.empty()) {
    xt = NiceTicks(x0, x1, std::max(2, static_cast<int>(pw / 110)));
  } else {
    for (const auto& category : c.x_categories) xt.push_back(category.first);
  }
  const std::vector<double> yt = NiceTicks(y0, y1, std::max(3, static_cast<int>(ph / 40)));
  for (const double t : xt) {
    o += "<line x1=\"" + Num(X(t)) + "\" y1=\"" + Num(top) + "\" x2=\"" + Num(X(t)) + "\" y2=\"" + Num(top + ph) +
         "\" stroke=\"#e4e4e4\"/>\n";
  }
  std::vector<std::pair<double, std::string>> ylabels;
  const double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
  for (const double t : yt) ylabels.emplace_back(Y(t), TickText(t, ystep));
  for (const auto& [py, text] : ylabels) {
    o += "<line x1=\"" + Num(left) + "\" y1=\"" + Num(py) + "\" x2=\"" + Num(left + pw) + "\" y2=\"" + Num(py) +
         "\" stroke=\"#e4e4e4\"/>\n";
  }
  for (const Cell& cell : c.cells) {
    const double xa = X(cell.x - 0.5 * c.cell_size), ya = Y(cell.y + 0.5 * c.cell_size);
    const double w = std::max(X(cell.x + 0.5 * c.cell_size) - xa, 1.0);
    const double h = std::max(Y(cell.y - 0.5 * c.cell_size) - ya, 1.0);
    o += "<rect x=\"" + Num(xa) + "\" y=\"" + Num(ya) + "\" width=\"" + Num(w) + "\" height=\"" + Num(h) +
         "\" fill=\"" + cell.color + "\"/>\n";
  }
  for (const Polygon& p : c.polygons) {
    o += "<polygon points=\"";
    for (const auto& q : p.corners) o += Num(X(q.x())) + "," + Num(Y(q.y())) + " ";
    std::snprintf(buf, sizeof(buf), "\" fill=\"none\" stroke=\"%s\" stroke-width=\"%s\"%s/>\n", p.stroke.c_str(),
                  p.dashed ? "2" : "1.2", p.dashed ? " stroke-dasharray=\"6,4\"" : "");
    o += buf;
  }
  for (const Series& s : c.series) {
    const std::string dash = s.dashed ? " stroke-dasharray=\"6,4\"" : "";
    if (s.style == Series::Style::kPoints) {
      std::snprintf(buf, sizeof(buf), "%g", s.opacity);
      o += "<g" + (s.svg_class.empty() ? std::string() : " class=\"" + XmlEscape(s.svg_class) + "\"") + " fill=\"" +
           s.color + "\" fill-opacity=\"" + buf + "\">\n";
      for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
        if (!std::isfinite(s.y[i]) || !std::isfinite(s.x[i])) continue;
        o += "<circle cx=\"" + Num(X(s.x[i])) + "\" cy=\"" + Num(Y(s.y[i])) + "\" r=\"" + Num(s.width) + "\"";
        if (s.data_values) {
          std::snprintf(buf, sizeof(buf), " data-x=\"%.6g\" data-y=\"%.6g\"", s.x[i], s.y[i]);
          o += buf;
        }
        if (i < s.titles.size() && !s.titles[i].empty()) {
          o += "><title>" + XmlEscape(s.titles[i]) + "</title></circle>\n";
        } else {
          o += "/>\n";
        }
      }
      o += "</g>\n";
      continue;
    }
    std::string d;
    bool pen = false;
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i])) {
        pen = false;
        continue;
      }
      const double px = X(s.x[i]), py = Y(s.y[i]);
      if (!pen) d += "M" + Num(px) + "," + Num(py);
      else if (s.style == Series::Style::kStep) d += "H" + Num(px) + "V" + Num(py);
      else d += "L" + Num(px) + "," + Num(py);
      pen = true;
    }
    std::snprintf(buf, sizeof(buf), "\" fill=\"none\" stroke=\"%s\" stroke-width=\"%.1f\"%s/>\n", s.color.c_str(),
                  s.width, dash.c_str());
    o += "<path" + (s.svg_class.empty() ? std::string() : " class=\"" + XmlEscape(s.svg_class) + "\"") + " d=\"" + d + buf;
  }
  for (const Ellipse& e : c.ellipses) {
    double a, b, angle;
    EllipseAxes(e.cov, &a, &b, &angle);
    const double rx = a / (x1 - x0) * pw, ry = b / (y1 - y0) * ph;
    std::snprintf(buf, sizeof(buf),
                  "<ellipse cx=\"%.1f\" cy=\"%.1f\" rx=\"%.1f\" ry=\"%.1f\" transform=\"rotate(%.2f %.1f %.1f)\" "
                  "fill=\"none\" stroke=\"%s\" stroke-width=\"2.5\"%s/>\n",
                  X(e.center.x()), Y(e.center.y()), rx, ry, -angle * 180.0 / kPi, X(e.center.x()), Y(e.center.y()),
                  e.color.c_str(), e.dashed ? " stroke-dasharray=\"6,4\"" : "");
    o += buf;
  }
  o += "</g>\n";
  // Frame, tick labels, axis labels.
  o += "<rect x=\"" + Num(left) + "\" y=\"" + Num(top) + "\" width=\"" + Num(pw) + "\" height=\"" + Num(ph) +
       "\" fill=\"none\" stroke=\"#444\"/>\n";
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1.0;
  for (size_t i = 0; i < xt.size(); ++i) {
    const std::string label = c.x_categories.empty() ? TickText(xt[i], xstep) : XmlEscape(c.x_categories[i].second);
    o += "<text x=\"" + Num(X(xt[i])) + "\" y=\"" + Num(top + ph + 17) + "\" text-anchor=\"middle\">" + label +
         "</text>\n";
  }
  for (const auto& [py, text] : ylabels) {
    o += "<text x=\"" + Num(left - 6) + "\" y=\"" + Num(py + 4) + "\" text-anchor=\"end\">" + text + "</text>\n";
  }
  o += "<text x=\"" + Num(left + pw / 2) + "\" y=\"" + Num(c.height_px - 8.0) + "\" text-anchor=\"middle\">" +
       XmlEscape(c.x_label) + "</text>\n";
  o += "<text transform=\"translate(16 " + Num(top + ph / 2) + ") rotate(-90)\" text-anchor=\"middle\">" +
       XmlEscape(c.y_label) + "</text>\n";
  o += "</svg>\n";
  return o;
}

std::string RenderSkyplot(const Skyplot& p) {
  const double size = p.size_px, cx = size / 2, cy = size / 2 + 10, r = size / 2 - 34;
  const auto xy = [&](double az_deg, double el_deg, double* x, double* y) {
    const double rr = r * (90.0 - std::clamp(el_deg, 0.0, 90.0)) / 90.0;
    *x = cx + rr * std::sin(az_deg * kPi / 180.0);
    *y = cy - rr * std::cos(az_deg * kPi / 180.0);
  };
  std::string o;
  char buf[512];
  const double height = size + 74;
  std::snprintf(buf, sizeof(buf),
                "<svg class=\"skyplot\" xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 %.0f %.0f\" width=\"%.0f\" "
                "height=\"%.0f\" font-family=\"sans-serif\" font-size=\"12\">\n",
                size, height, size, height);
  o += buf;
  o += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  if (!p.title.empty()) {
    o += "<text x=\"" + Num(cx) + "\" y=\"14\" text-anchor=\"middle\" font-weight=\"bold\">" + XmlEscape(p.title) +
         "</text>\n";
  }
  for (int el = 0; el < 90; el += 30) {
    std::snprintf(buf, sizeof(buf), "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\" fill=\"none\" stroke=\"#bbb\"/>\n", cx,
                  cy, r * (90 - el) / 90.0);
    o += buf;
    std::snprintf(buf, sizeof(buf), "<text x=\"%.1f\" y=\"%.1f\" fill=\"#888\" font-size=\"10\">%d&#176;</text>\n",
                  cx + 3, cy - r * (90 - el) / 90.0 + 11, el);
    o += buf;
  }
  std::snprintf(buf, sizeof(buf),
                "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#ddd\"/><line x1=\"%.1f\" y1=\"%.1f\" "
                "x2=\"%.1f\" y2=\"%.1f\" stroke=\"#ddd\"/>\n",
                cx - r, cy, cx + r, cy, cx, cy - r, cx, cy + r);
  o += buf;
  const struct {
    const char* text;
    double x, y;
  } compass[] = {{"N", cx, cy - r - 6}, {"E", cx + r + 12, cy + 4}, {"S", cx, cy + r + 16}, {"W", cx - r - 12, cy + 4}};
  for (const auto& k : compass) {
    std::snprintf(buf, sizeof(buf), "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\" font-weight=\"bold\">%s</text>\n",
                  k.x, k.y, k.text);
    o += buf;
  }
  for (const auto& edge : p.edges) {
    if (edge.empty()) continue;
    o += "<polygon fill=\"#4060a0\" fill-opacity=\"0.35\" stroke=\"#203060\" stroke-width=\"1.5\" points=\"";
    double x, y;
    for (const auto& [az, el] : edge) {
      xy(az, el, &x, &y);
      o += Num(x) + "," + Num(y) + " ";
    }
    for (auto it = edge.rbegin(); it != edge.rend(); ++it) {
      xy(it->first, 0.0, &x, &y);
      o += Num(x) + "," + Num(y) + " ";
    }
    o += "\"/>\n";
  }
  for (const SkySat& s : p.sats) {
    const char* color = s.state == "los" ? "#2a9d2a" : s.state == "nlos" ? "#d62728" : s.state == "near_boundary" ? "#ff9900" : "#888";
    double x, y;
    xy(s.azimuth_deg, s.elevation_deg, &x, &y);
    std::snprintf(buf, sizeof(buf), "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"7\" fill=\"%s\" stroke=\"#222\"><title>", x, y,
                  color);
    o += buf + XmlEscape(s.tooltip.empty() ? s.id : s.tooltip) + "</title></circle>\n";
    std::snprintf(buf, sizeof(buf), "<text x=\"%.1f\" y=\"%.1f\">%s</text>\n", x + 9, y - 6, XmlEscape(s.id).c_str());
    o += buf;
  }
  // Legend.
  const struct {
    const char* color;
    const char* text;
  } legend[] = {{"#2a9d2a", "LOS"}, {"#d62728", "NLOS (excluded)"}, {"#ff9900", "near boundary"}, {"#888", "no decision"}};
  double lx = 10;
  for (const auto& l : legend) {
    std::snprintf(buf, sizeof(buf), "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"6\" fill=\"%s\"/><text x=\"%.1f\" y=\"%.1f\">%s</text>\n",
                  lx + 6, height - 32, l.color, lx + 16, height - 28, l.text);
    o += buf;
    lx += 26 + 7.0 * std::string(l.text).size();
  }
  std::snprintf(buf, sizeof(buf),
                "<rect x=\"10\" y=\"%.1f\" width=\"12\" height=\"12\" fill=\"#4060a0\" fill-opacity=\"0.35\" "
                "stroke=\"#203060\"/><text x=\"28\" y=\"%.1f\">extended bus box: its top edge, filled down to the horizon</text>\n",
                height - 16, height - 6);
  o += buf;
  o += "</svg>\n";
  return o;
}

}  // namespace skygraph::report
