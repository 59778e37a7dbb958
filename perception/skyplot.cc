#include "perception/skyplot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/constants.h"

namespace skygraph::perception {
namespace {

constexpr double kTwoPi = 2.0 * kPi;

double Wrap2Pi(double a) {
  a = std::fmod(a, kTwoPi);
  return a < 0 ? a + kTwoPi : a;
}
double WrapPi(double a) {  // (-pi, pi]
  a = Wrap2Pi(a);
  return a > kPi ? a - kTwoPi : a;
}

Eigen::Vector3d Direction(double az, double el) {
  return Eigen::Vector3d(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el));
}

std::string Fmt(const char* format, double a, double b = 0.0, double c = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof(buf), format, a, b, c);
  return buf;
}

}  // namespace

bool EdgeElevation(const Box3& box, double az, double* el_out) {
  constexpr double kStep = 0.25 * kDegToRad;
  double prev = 0.5 * kPi;  // zenith: a box above the antenna would block it; treat as hit test below
  if (box.Intersect(Eigen::Vector3d::Zero(), Direction(az, prev))) {
    *el_out = prev;
    return true;
  }
  for (double el = prev - kStep; el >= -0.5 * kPi; el -= kStep) {
    if (box.Intersect(Eigen::Vector3d::Zero(), Direction(az, el))) {
      double hit = el, miss = prev;
      for (int i = 0; i < 20; ++i) {
        const double mid = 0.5 * (hit + miss);
        (box.Intersect(Eigen::Vector3d::Zero(), Direction(az, mid)) ? hit : miss) = mid;
      }
      *el_out = hit;
      return true;
    }
    prev = el;
  }
  return false;
}

bool SkyplotEdge::Contains(double az) const { return Wrap2Pi(az - az_min_rad) <= span_rad; }

double SkyplotEdge::DistanceToBeam(double az) const {
  if (span_rad >= kTwoPi) return kPi;
  const double a = Wrap2Pi(az - az_min_rad), b = Wrap2Pi(az_min_rad + span_rad - az);
  return std::min(std::min(a, kTwoPi - a), std::min(b, kTwoPi - b));
}

SkyplotEdge ProjectTopEdge(const Box3& box, double step_rad) {
  SkyplotEdge e;
  // Edge beams: extreme azimuths of the corners around the centre's azimuth.
  const double c = std::atan2(box.center_m.x(), box.center_m.y());
  double lo = 0.0, hi = 0.0;
  bool first = true;
  for (const Eigen::Vector3d& p : box.Corners()) {
    const double d = WrapPi(std::atan2(p.x(), p.y()) - c);
    lo = first ? d : std::min(lo, d);
    hi = first ? d : std::max(hi, d);
    first = false;
  }
  // The antenna under (or inside) the box's footprint: every azimuth is covered.
  const Eigen::Vector3d local = box.axes.transpose() * (-box.center_m);
  const bool under = std::abs(local.x()) <= box.half_extent_m.x() && std::abs(local.y()) <= box.half_extent_m.y();
  if (under || hi - lo >= kPi) {
    e.az_min_rad = 0.0;
    e.span_rad = kTwoPi;
  } else {
    e.az_min_rad = Wrap2Pi(c + lo);
    e.span_rad = hi - lo;
  }
  const int n = std::max(2, static_cast<int>(std::ceil(e.span_rad / step_rad)) + 1);
  for (int i = 0; i < n; ++i) {
    const double az = Wrap2Pi(e.az_min_rad + e.span_rad * i / (n - 1));
    double el = 0.0;
    if (EdgeElevation(box, az, &el)) e.top.push_back(AzEl{az, el});
  }
  return e;
}

const char* NlosMethodName(NlosMethod method) { return method == NlosMethod::kPaper ? "paper" : "geometric"; }
bool ParseNlosMethod(const std::string& text, NlosMethod* method) {
  if (text == "paper") {
    *method = NlosMethod::kPaper;
  } else if (text == "geometric") {
    *method = NlosMethod::kGeometric;
  } else {
    return false;
  }
  return true;
}

std::string LosOptions::Validate() const {
  if (!(paper.area_threshold_deg2 >= 0.0)) return "los: area_threshold_deg2 must be >= 0";
  if (!(paper.theta_threshold_deg >= 0.0 && paper.theta_threshold_deg < 90.0)) return "los: theta_threshold_deg must be in [0, 90)";
  if (!std::isfinite(paper.snr_threshold_dbhz)) return "los: snr_threshold_dbhz must be finite";
  if (!(margin_deg >= 0.0 && margin_deg < 30.0)) return "los: margin_deg must be in [0, 30)";
  if (!(edge_step_deg > 0.0 && edge_step_deg <= 10.0)) return "los: edge_step_deg must be in (0, 10]";
  if (!(possible.drop_db >= 0.0 && possible.drop_sigmas >= 0.0 && possible.quantile >= 0.0 &&
        possible.quantile <= 1.0 && possible.min_samples >= 1 && possible.band_deg > 0.0 &&
        possible.band_deg <= 90.0 && possible.spread_deg >= 0.0 && std::isfinite(possible.min_excess_m) &&
        possible.strong_min_excess_m >= 0.0 && std::isfinite(possible.strong_min_excess_m))) {
    return "los: possible bus: need drop_db >= 0, drop_sigmas >= 0, quantile in [0, 1], min_samples >= 1, "
           "band_deg in (0, 90], spread_deg >= 0, min_excess_m finite, strong_min_excess_m >= 0 and finite";
  }
  return "";
}

std::vector<LineOfSight> LosClassifier::Classify(const std::vector<Box3>& buses, const std::vector<SatDirection>& sats) const {
  std::vector<LineOfSight> out;
  out.reserve(sats.size());
  std::vector<SkyplotEdge> edges;
  if (options_.method == NlosMethod::kPaper) {
    for (const Box3& b : buses) edges.push_back(ProjectTopEdge(b, options_.edge_step_deg * kDegToRad));
  }
  for (const SatDirection& s : sats) {
    if (buses.empty()) {
      out.push_back(LineOfSight{LosState::kLos, "no bus"});
    } else {
      out.push_back(options_.method == NlosMethod::kPaper ? Paper(buses, edges, s) : Geometric(buses, s));
    }
  }
  return out;
}

LineOfSight LosClassifier::Paper(const std::vector<Box3>& buses, const std::vector<SkyplotEdge>& edges,
                                 const SatDirection& s) const {
  const PaperNlosOptions& p = options_.paper;
  const double az = s.azel.azimuth_rad, el = s.azel.elevation_rad;
  LineOfSight near{LosState::kLos, ""};
  for (size_t i = 0; i < buses.size(); ++i) {
    const SkyplotEdge& e = edges[i];
    if (!e.Contains(az)) continue;  // outside the edge beams of this bus
    double el_edge = 0.0;
    if (!EdgeElevation(buses[i], az, &el_edge) || el >= el_edge) continue;  // above the edge
    const std::string bus = "bus " + std::to_string(i);
    if (e.DistanceToBeam(az) * kRadToDeg < p.theta_threshold_deg) {
      near = {LosState::kNearBoundary, bus + Fmt(" within %.1f deg of an edge beam (%.2f deg)", p.theta_threshold_deg,
                                                 e.DistanceToBeam(az) * kRadToDeg)};
      continue;
    }
    const double depth_deg = (el_edge - el) * kRadToDeg;
    const double area = 0.5 * std::min(e.span_rad, kPi) * kRadToDeg * depth_deg;
    if (area <= p.area_threshold_deg2) {
      near = {LosState::kNearBoundary, bus + Fmt(" S %.1f deg2 <= %.1f (%.2f deg below the edge)", area,
                                                 p.area_threshold_deg2, depth_deg)};
      continue;
    }
    if (HasValue(s.cn0_dbhz) && s.cn0_dbhz >= p.snr_threshold_dbhz) {
      if (near.state != LosState::kNearBoundary) {
        near = {LosState::kLos, bus + Fmt(" behind the edge but C/N0 %.1f >= %.1f dB-Hz: kept", s.cn0_dbhz, p.snr_threshold_dbhz)};
      }
      continue;
    }
    return {LosState::kNlos, bus + Fmt(" edge %+.1f deg above, S %.1f deg2 > %.1f", depth_deg, area, p.area_threshold_deg2)};
  }
  if (near.reason.empty()) near.reason = "clear of the buses";
  return near;
}

Cn0Profile::Cn0Profile(double band_deg)
    : band_rad_(std::max(band_deg, 0.1) * kDegToRad),
      hist_(static_cast<size_t>(std::ceil(0.5 * kPi / band_rad_)) + 1, std::vector<int>(kBins, 0)),
      count_(hist_.size(), 0) {}

int Cn0Profile::Band(double el) const {
  const int b = static_cast<int>(std::floor(std::clamp(el, 0.0, 0.5 * kPi) / band_rad_));
  return std::min(b, static_cast<int>(hist_.size()) - 1);
}

void Cn0Profile::Add(double el, double cn0) {
  if (!HasValue(cn0) || !std::isfinite(el)) return;
  const int bin = std::clamp(static_cast<int>(cn0 * 4.0), 0, kBins - 1);
  const int b = Band(el);
  ++hist_[b][bin];
  ++count_[b];
}

int Cn0Profile::Samples(double el) const { return std::isfinite(el) ? count_[Band(el)] : 0; }

bool Cn0Profile::Expected(double el, double quantile, int min_samples, double* cn0, double spread_rad,
                          double* spread_db) const {
  if (!std::isfinite(el)) return false;
  const int b = Band(el), bands = static_cast<int>(hist_.size());
  const int widest = static_cast<int>(std::floor(std::max(spread_rad, 0.0) / band_rad_ + 1e-9));
  int lo = b, hi = b, n = count_[b];
  for (int w = 1; w <= widest && n < std::max(min_samples, 1); ++w) {
    if (b - w >= 0) n += count_[lo = b - w];
    if (b + w < bands) n += count_[hi = b + w];
  }
  if (n < std::max(min_samples, 1)) return false;
  *cn0 = Quantile(lo, hi, n, quantile);
  if (spread_db != nullptr) {
    constexpr double kZ90MinusZ75 = 1.2816 - 0.6745;  // of a standard normal
    *spread_db = (Quantile(lo, hi, n, 0.9) - Quantile(lo, hi, n, 0.75)) / kZ90MinusZ75;
  }
  return true;
}

double Cn0Profile::Quantile(int lo, int hi, int n, double quantile) const {
  const double want = std::clamp(quantile, 0.0, 1.0) * n;
  int seen = 0;
  for (int k = 0; k < kBins; ++k) {
    for (int band = lo; band <= hi; ++band) seen += hist_[band][k];
    if (seen >= want) return (k + 0.5) * 0.25;
  }
  return (kBins - 0.5) * 0.25;
}

bool LosClassifier::WeakSignal(const SatDirection& s, const Cn0Profile& profile, std::string* note) const {
  const PossibleBusOptions& p = options_.possible;
  double expected = 0.0, spread = 0.0;
  if (!HasValue(s.cn0_dbhz)) {
    *note = "no C/N0";
    return false;
  }
  if (!profile.Expected(s.azel.elevation_rad, p.quantile, p.min_samples, &expected, p.spread_deg * kDegToRad,
                        p.drop_sigmas > 0.0 ? &spread : nullptr)) {
    *note = "the C/N0 of this elevation is not learned yet";
    return false;
  }
  const double drop = std::max(p.drop_db, p.drop_sigmas * spread);
  const std::string why =
      drop > p.drop_db ? Fmt(" (%.1f dB: %.1f sigmas of a %.1f dB spread)", drop, p.drop_sigmas, spread) : "";
  const bool weak = s.cn0_dbhz <= expected - drop;
  *note = Fmt(weak ? "C/N0 %.1f <= %.1f dB-Hz" : "C/N0 %.1f > %.1f dB-Hz", s.cn0_dbhz, expected - drop) + why;
  return weak;
}

bool LosClassifier::ClassifyPossible(const std::vector<Box3>& possible, const SatDirection& s, const Cn0Profile& profile,
                                     LineOfSight* los) const {
  if (possible.empty() || los->state != LosState::kLos) return false;
  const Eigen::Vector3d d = Direction(s.azel.azimuth_rad, s.azel.elevation_rad);
  for (size_t i = 0; i < possible.size(); ++i) {
    double t = 0.0;
    if (!possible[i].Intersect(Eigen::Vector3d::Zero(), d, &t)) continue;
    const std::string bus = "possible bus " + std::to_string(i);
    std::string note;
    if (WeakSignal(s, profile, &note)) {
      *los = {LosState::kNlos, bus + Fmt(" ray enters the box at %.1f m and ", t) + note};
      return true;
    }
    los->reason = bus + " blocks the ray but " + note + ": kept";
  }
  return false;
}

bool LosClassifier::PossibleBlocks(const std::vector<Box3>& possible, const SatDirection& s) {
  const Eigen::Vector3d d = Direction(s.azel.azimuth_rad, s.azel.elevation_rad);
  for (const Box3& b : possible) {
    double t = 0.0;
    if (b.Intersect(Eigen::Vector3d::Zero(), d, &t)) return true;
  }
  return false;
}

bool LosClassifier::ClassifyNearBoundary(const SatDirection& s, const Cn0Profile& profile, LineOfSight* los) const {
  if (!options_.near_boundary_by_signal || los->state != LosState::kNearBoundary) return false;
  std::string note;
  if (WeakSignal(s, profile, &note)) {
    *los = {LosState::kNlos, los->reason + " and " + note};
    return true;
  }
  los->reason += " (" + note + ")";
  return false;
}

bool LosClassifier::ConfirmLate(double residual_m, LineOfSight* los) const {
  const double min = options_.possible.min_excess_m;
  if (residual_m >= min) {
    los->reason += Fmt(" and pseudorange %.1f >= %.1f m late", residual_m, min);
    return true;
  }
  *los = {LosState::kLos, los->reason + Fmt(" but pseudorange %.1f < %.1f m late: kept", residual_m, min)};
  return false;
}

bool LosClassifier::MarkStrongLate(double residual_m, LineOfSight* los) const {
  const double min = options_.possible.strong_min_excess_m;
  if (!(min > 0.0) || los->state != LosState::kLos || !(residual_m >= min)) return false;
  *los = {LosState::kNlos, los->reason + Fmt(", yet pseudorange %.1f >= %.1f m late without the box's satellites",
                                             residual_m, min)};
  return true;
}

LineOfSight LosClassifier::Geometric(const std::vector<Box3>& buses, const SatDirection& s) const {
  const double az = s.azel.azimuth_rad, el = s.azel.elevation_rad;
  const Eigen::Vector3d o = Eigen::Vector3d::Zero();
  auto first_hit = [&](const Eigen::Vector3d& d, double* t) {
    for (size_t i = 0; i < buses.size(); ++i) {
      if (buses[i].Intersect(o, d, t)) return static_cast<int>(i);
    }
    return -1;
  };
  double t = 0.0;
  const int hit = first_hit(Direction(az, el), &t);
  // Rays margin_deg away in 8 directions: any disagreement puts the satellite on the boundary.
  const double m = options_.margin_deg * kDegToRad;
  if (m > 0.0) {
    const double cos_el = std::max(std::cos(el), 1e-6);
    for (int k = 0; k < 8; ++k) {
      const double a = k * kPi / 4.0;
      double tk = 0.0;
      const int hk = first_hit(Direction(az + m * std::cos(a) / cos_el, el + m * std::sin(a)), &tk);
      if ((hk >= 0) != (hit >= 0)) {
        return {LosState::kNearBoundary, "bus " + std::to_string(hit >= 0 ? hit : hk) +
                                             Fmt(" edge within %.2f deg of the ray", options_.margin_deg)};
      }
    }
  }
  if (hit >= 0 && options_.geometric_snr && HasValue(s.cn0_dbhz) && s.cn0_dbhz >= options_.paper.snr_threshold_dbhz) {
    return {LosState::kLos, "bus " + std::to_string(hit) +
                                Fmt(" ray enters the box at %.1f m but C/N0 %.1f >= %.1f dB-Hz: kept", t, s.cn0_dbhz,
                                    options_.paper.snr_threshold_dbhz)};
  }
  if (hit >= 0) return {LosState::kNlos, "bus " + std::to_string(hit) + Fmt(" ray enters the box at %.1f m", t)};
  return {LosState::kLos, "clear of the buses"};
}

}  // namespace skygraph::perception
