#include "perception/deskew.h"

#include <cmath>

#include <Eigen/Geometry>  // cross


namespace skygraph::perception {
namespace {
constexpr double kTwoPi = 2.0 * 3.14159265358979323846;
}  // namespace

std::string LidarTurn::Validate() const {
  if (!(rate_hz > 0.0 && rate_hz <= 100.0)) return "lidar turn: rate_hz must be in (0, 100]";
  if (!std::isfinite(start_azimuth_rad)) return "lidar turn: start_azimuth_rad must be finite";
  return "";
}

void PointTimesFromAzimuth(const Points& points, const LidarTurn& turn, std::vector<float>* time_s) {
  time_s->resize(points.size());
  const double period = 1.0 / turn.rate_hz;
  for (size_t i = 0; i < points.size(); ++i) {
    double a = std::atan2(points[i].y(), points[i].x()) - turn.start_azimuth_rad;
    if (!turn.ccw) a = -a;
    a = std::fmod(a, kTwoPi);
    if (a < 0.0) a += kTwoPi;
    (*time_s)[i] = static_cast<float>((a / kTwoPi - 0.5) * period);
  }
}

void Deskew(const Points& raw, const std::vector<float>& time_s, const ScanMotion& motion, double ref_offset_s,
            Points* out) {
  out->resize(raw.size());
  const Eigen::Vector3d& w = motion.angular_rate_radps;
  for (size_t i = 0; i < raw.size(); ++i) {
    const double dt = static_cast<double>(time_s[i]) - ref_offset_s;
    const Eigen::Vector3d p = raw[i].cast<double>();
    // Exp(w dt) p to second order: the third-order term is below 1e-4 of
    // the range for 0.1 s at 50 deg/s.
    const Eigen::Vector3d wp = w.cross(p);
    (*out)[i] = (p + dt * wp + 0.5 * dt * dt * w.cross(wp) + motion.velocity_mps * dt).cast<float>();
  }
}

}  // namespace skygraph::perception
