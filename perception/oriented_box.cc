#include "perception/oriented_box.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace skygraph::perception {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;

double NormaliseYaw(double yaw) {  // to (-pi/2, pi/2]
  while (yaw > kPi / 2) yaw -= kPi;
  while (yaw <= -kPi / 2) yaw += kPi;
  return yaw;
}

// The closeness score of yaw theta; a and b are scratch buffers.
double Closeness(const std::vector<Eigen::Vector2d>& p, double theta, double d0, std::vector<double>* a,
                 std::vector<double>* b) {
  const double c = std::cos(theta), s = std::sin(theta);
  const size_t n = p.size();
  a->resize(n);
  b->resize(n);
  double min1 = std::numeric_limits<double>::max(), max1 = -min1, min2 = min1, max2 = -min1;
  for (size_t i = 0; i < n; ++i) {
    const double u = c * p[i].x() + s * p[i].y(), v = -s * p[i].x() + c * p[i].y();
    (*a)[i] = u;
    (*b)[i] = v;
    min1 = std::min(min1, u);
    max1 = std::max(max1, u);
    min2 = std::min(min2, v);
    max2 = std::max(max2, v);
  }
  double score = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double u = (*a)[i], v = (*b)[i];
    const double d1 = std::min(max1 - u, u - min1), d2 = std::min(max2 - v, v - min2);
    score += 1.0 / std::max(std::min(d1, d2), d0);
  }
  return score;
}

}  // namespace

Eigen::Vector2d OrientedBox::LengthAxis() const { return Eigen::Vector2d(std::cos(yaw_rad), std::sin(yaw_rad)); }
Eigen::Vector2d OrientedBox::WidthAxis() const { return Eigen::Vector2d(-std::sin(yaw_rad), std::cos(yaw_rad)); }

std::vector<Eigen::Vector3d> OrientedBox::Corners() const {
  std::vector<Eigen::Vector3d> out;
  const Eigen::Vector2d u = LengthAxis() * 0.5 * length_m, v = WidthAxis() * 0.5 * width_m;
  for (double z : {BottomZ(), TopZ()}) {
    for (const Eigen::Vector2d& d : {Eigen::Vector2d(u + v), Eigen::Vector2d(u - v), Eigen::Vector2d(-u - v), Eigen::Vector2d(-u + v)}) {
      out.emplace_back(center_m.x() + d.x(), center_m.y() + d.y(), z);
    }
  }
  return out;
}

std::string BoxFitOptions::Validate() const {
  if (!(coarse_step_deg > 0.0 && coarse_step_deg <= 15.0)) return "box: coarse_step_deg must be in (0, 15]";
  if (!(fine_step_deg > 0.0 && fine_step_deg <= coarse_step_deg)) return "box: fine_step_deg must be in (0, coarse_step_deg]";
  if (!(grid_m >= 0.0)) return "box: grid_m must be >= 0";
  if (!(min_distance_m > 0.0)) return "box: min_distance_m must be > 0";
  return "";
}

std::string BusSize::Validate() const {
  if (!(length_m > 0.0 && width_m > 0.0 && height_m > 0.0)) return "bus size: length, width and height must be > 0";
  return "";
}

OrientedBox FitOrientedBox(const Points& points, const std::vector<int>& indices, const BoxFitOptions& o) {
  OrientedBox box;
  if (indices.empty()) return box;
  // Thinned 2D points, relative to the first point (keeps the sums well conditioned).
  const Eigen::Vector2d origin = points[indices[0]].head<2>().cast<double>();
  std::vector<Eigen::Vector2d> p2;
  double zmin = std::numeric_limits<double>::max(), zmax = -zmin;
  {
    // One point per occupied grid_m cell (its centre): a bitmap over the cluster's extent.
    double xmin = std::numeric_limits<double>::max(), ymin = xmin, xmax = -xmin, ymax = -xmin;
    for (int i : indices) {
      const Eigen::Vector3f& p = points[i];
      zmin = std::min(zmin, static_cast<double>(p.z()));
      zmax = std::max(zmax, static_cast<double>(p.z()));
      xmin = std::min(xmin, p.x() - origin.x());
      xmax = std::max(xmax, p.x() - origin.x());
      ymin = std::min(ymin, p.y() - origin.y());
      ymax = std::max(ymax, p.y() - origin.y());
    }
    const double g = o.grid_m;
    const int64_t w = g > 0.0 ? static_cast<int64_t>((xmax - xmin) / g) + 1 : 0;
    const int64_t h = g > 0.0 ? static_cast<int64_t>((ymax - ymin) / g) + 1 : 0;
    if (g > 0.0 && w * h <= (int64_t{1} << 22)) {
      thread_local std::vector<uint8_t> seen;
      seen.assign(static_cast<size_t>(w * h), 0);
      for (int i : indices) {
        const double x = points[i].x() - origin.x(), y = points[i].y() - origin.y();
        const int64_t cx = static_cast<int64_t>((x - xmin) / g), cy = static_cast<int64_t>((y - ymin) / g);
        uint8_t& s = seen[static_cast<size_t>(cy * w + cx)];
        if (s) continue;
        s = 1;
        p2.emplace_back(xmin + (cx + 0.5) * g, ymin + (cy + 0.5) * g);
      }
    } else {
      for (int i : indices) p2.emplace_back(points[i].x() - origin.x(), points[i].y() - origin.y());
    }
  }
  // Coarse then fine yaw search of the closeness criterion.
  std::vector<double> buf_a, buf_b;
  double best_theta = 0.0, best = -1.0;
  const double coarse = o.coarse_step_deg * kDegToRad, fine = o.fine_step_deg * kDegToRad;
  // The coarse search runs on at most kCoarsePoints of the thinned points (a regular stride).
  constexpr size_t kCoarsePoints = 256;
  std::vector<Eigen::Vector2d> sample;
  const std::vector<Eigen::Vector2d>* coarse_points = &p2;
  if (p2.size() > kCoarsePoints) {
    const double stride = static_cast<double>(p2.size()) / kCoarsePoints;
    for (size_t k = 0; k < kCoarsePoints; ++k) sample.push_back(p2[static_cast<size_t>(k * stride)]);
    coarse_points = &sample;
  }
  for (double t = 0.0; t < kPi / 2 - 1e-9; t += coarse) {
    const double s = Closeness(*coarse_points, t, o.min_distance_m, &buf_a, &buf_b);
    if (s > best) {
      best = s;
      best_theta = t;
    }
  }
  best = Closeness(p2, best_theta, o.min_distance_m, &buf_a, &buf_b);
  // Refinement: steps halving from the coarse step down to the fine step
  // around the best yaw so far (the score is smooth near its maximum).
  for (double step = 0.5 * coarse; step >= fine - 1e-12; step *= 0.5) {
    const double center_theta = best_theta;
    for (double t : {center_theta - step, center_theta + step}) {
      const double s = Closeness(p2, t, o.min_distance_m, &buf_a, &buf_b);
      if (s > best) {
        best = s;
        best_theta = t;
      }
    }
  }
  // Extents on the best axes, from all points (not the thinned ones).
  const double c = std::cos(best_theta), s = std::sin(best_theta);
  double min1 = std::numeric_limits<double>::max(), max1 = -min1, min2 = min1, max2 = -min1;
  for (int i : indices) {
    const double x = points[i].x() - origin.x(), y = points[i].y() - origin.y();
    const double a = c * x + s * y, b = -s * x + c * y;
    min1 = std::min(min1, a);
    max1 = std::max(max1, a);
    min2 = std::min(min2, b);
    max2 = std::max(max2, b);
  }
  const double ca = 0.5 * (min1 + max1), cb = 0.5 * (min2 + max2);
  box.center_m = Eigen::Vector3d(origin.x() + c * ca - s * cb, origin.y() + s * ca + c * cb, 0.5 * (zmin + zmax));
  box.height_m = zmax - zmin;
  const double e1 = max1 - min1, e2 = max2 - min2;
  if (e1 >= e2) {
    box.length_m = e1;
    box.width_m = e2;
    box.yaw_rad = NormaliseYaw(best_theta);
  } else {
    box.length_m = e2;
    box.width_m = e1;
    box.yaw_rad = NormaliseYaw(best_theta + kPi / 2);
  }
  return box;
}

OrientedBox ExtendBox(const OrientedBox& box, const BusSize& size, const Eigen::Vector3d& sensor_m, double ground_z_m,
                      const CutExtents& cut) {
  OrientedBox out = box;
  const Eigen::Vector2d u = box.LengthAxis(), v = box.WidthAxis();
  const Eigen::Vector2d rel = sensor_m.head<2>() - box.center_m.head<2>();
  const double sv = rel.dot(v);
  Eigen::Vector2d center = box.center_m.head<2>();
  // Along the bus: towards the cut end(s). Across: away from the sensor.
  const double along_target = cut.end_face ? size.width_m : size.length_m;
  const double across_target = cut.end_face ? size.length_m : size.width_m;
  const double dl = cut.end_min || cut.end_max ? std::max(0.0, along_target - box.length_m) : 0.0;
  if (cut.end_min && !cut.end_max) center -= u * 0.5 * dl;
  if (cut.end_max && !cut.end_min) center += u * 0.5 * dl;
  const double dw = std::max(0.0, across_target - box.width_m);
  center -= v * (sv >= 0.0 ? 1.0 : -1.0) * 0.5 * dw;
  out.length_m = box.length_m + dl;
  out.width_m = box.width_m + dw;
  const double bottom = std::min(box.BottomZ(), ground_z_m);
  const double seen_top = std::isnan(cut.top_z_m) ? box.TopZ() : cut.top_z_m;
  const double top = cut.top ? std::max(seen_top, bottom + size.height_m) : seen_top + 0.5 * cut.top_gap_m;
  out.height_m = top - bottom;
  out.center_m = Eigen::Vector3d(center.x(), center.y(), 0.5 * (top + bottom));
  return out;
}

}  // namespace skygraph::perception
