#include "perception/tracker.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <tuple>

#include <Eigen/Dense>

namespace skygraph::perception {
namespace {

// Measurement covariance of an extended box's centre.
Eigen::Matrix2d CentreCovariance(const BusMeasurement& m, double sigma_m) {
  const Eigen::Vector2d u = m.box.axes.col(0).head<2>().normalized();
  const double along = sigma_m * sigma_m + 0.25 * m.extension_m * m.extension_m;
  return along * u * u.transpose() + sigma_m * sigma_m * (Eigen::Matrix2d::Identity() - u * u.transpose());
}

}  // namespace

RayEvidence LookInto(const Points& points, const Box3& box, double face_margin_m, const std::optional<AxisBox>& ego,
                     double through_inset_m) {
  RayEvidence e;
  Box3 inset = box;
  for (int k = 0; k < 2; ++k) {
    inset.half_extent_m[k] = std::max(box.half_extent_m[k] - through_inset_m, 0.5 * box.half_extent_m[k]);
  }
  const bool use_inset = through_inset_m > 0.0;
  const std::vector<Eigen::Vector3d> corners = box.Corners();
  if (ego && !ego->Contains(Eigen::Vector3f::Zero())) {  // a footprint around the sensor hides nothing it can tell
    e.probes = static_cast<int>(corners.size()) + 1;     // the corners and the centre
    e.shadowed = ego->SegmentCrosses(box.center_m);
    for (const Eigen::Vector3d& c : corners) e.shadowed += ego->SegmentCrosses(c);
  }
  // Only rays within the box's azimuth interval can enter it.
  const double az_c = std::atan2(box.center_m.y(), box.center_m.x());
  double lo = 0.0, hi = 0.0;
  for (const Eigen::Vector3d& c : corners) {
    double a = std::atan2(c.y(), c.x()) - az_c;
    a = std::remainder(a, 2.0 * 3.14159265358979323846);
    lo = std::min(lo, a);
    hi = std::max(hi, a);
  }
  const bool around = box.Intersect(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()) || hi - lo > 3.0;
  const Eigen::Vector2d d_lo(std::cos(az_c + lo), std::sin(az_c + lo)), d_hi(std::cos(az_c + hi), std::sin(az_c + hi));
  for (const Eigen::Vector3f& pf : points) {
    if (!around) {
      const double x = pf.x(), y = pf.y();
      if (d_lo.x() * y - d_lo.y() * x < 0.0 || x * d_hi.y() - y * d_hi.x() < 0.0) continue;
    }
    const Eigen::Vector3d p = pf.cast<double>();
    const double r = p.norm();
    if (r < 1e-3) continue;
    double t_enter = 0.0;
    if (!box.Intersect(Eigen::Vector3d::Zero(), p / r, &t_enter)) continue;
    if (r < t_enter - face_margin_m) {
      ++e.blocked;
    } else if (r <= t_enter + face_margin_m) {
      ++e.face;
    } else if (!use_inset) {
      ++e.through;
    } else {
      double t_inset = 0.0;
      if (inset.Intersect(Eigen::Vector3d::Zero(), p / r, &t_inset) && r > t_inset + face_margin_m) ++e.through;
    }
  }
  return e;
}

double FootprintOverlap(const Box3& a, const Box3& b) {
  const auto area = [](const Box3& x) { return x.half_extent_m.x() * x.half_extent_m.y(); };
  const Box3& small = area(a) <= area(b) ? a : b;
  const Box3& large = &small == &a ? b : a;
  Eigen::Vector2d su = small.axes.col(0).head<2>(), sv = small.axes.col(1).head<2>();
  Eigen::Vector2d lu = large.axes.col(0).head<2>(), lv = large.axes.col(1).head<2>();
  if (!(su.norm() > 1e-9 && sv.norm() > 1e-9 && lu.norm() > 1e-9 && lv.norm() > 1e-9)) return 0.0;
  su.normalize();
  sv.normalize();
  lu.normalize();
  lv.normalize();
  constexpr int kU = 21, kV = 7;
  int inside = 0;
  for (int i = 0; i < kU; ++i) {
    for (int j = 0; j < kV; ++j) {
      const double fu = (i + 0.5) / kU * 2.0 - 1.0, fv = (j + 0.5) / kV * 2.0 - 1.0;
      const Eigen::Vector2d p =
          small.center_m.head<2>() + fu * small.half_extent_m.x() * su + fv * small.half_extent_m.y() * sv;
      const Eigen::Vector2d d = p - large.center_m.head<2>();
      inside += std::abs(d.dot(lu)) <= large.half_extent_m.x() && std::abs(d.dot(lv)) <= large.half_extent_m.y();
    }
  }
  return static_cast<double>(inside) / (kU * kV);
}

std::string TrackerOptions::Validate() const {
  if (!(gate_m > 0.0)) return "tracker: gate_m must be > 0";
  if (!(max_unseen_s >= 0.0 && max_hidden_s >= 0.0)) return "tracker: max_unseen_s and max_hidden_s must be >= 0";
  if (min_through < 1 || !(through_fraction > 0.0 && through_fraction <= 1.0)) {
    return "tracker: need min_through >= 1 and through_fraction in (0, 1]";
  }
  if (!(accel_sigma_mps2 > 0.0 && position_sigma_m > 0.0 && initial_speed_sigma_mps > 0.0 && max_speed_mps > 0.0)) {
    return "tracker: accel_sigma_mps2, position_sigma_m, initial_speed_sigma_mps and max_speed_mps must be > 0";
  }
  if (!(face_keep_s >= 0.0) || face_confirm_hits < 1 || face_min_points < 1) {
    return "tracker: need face_keep_s >= 0, face_confirm_hits >= 1 and face_min_points >= 1";
  }
  if (!(ego_hidden_keep_s >= 0.0)) return "tracker: ego_hidden_keep_s must be >= 0";
  if (!(lateral_speed_sigma_mps > 0.0)) return "tracker: lateral_speed_sigma_mps must be > 0";
  if (!(rest_speed_mps >= 0.0)) return "tracker: rest_speed_mps must be >= 0";
  if (!(max_overlap >= 0.0 && max_overlap <= 1.0)) return "tracker: max_overlap must be in [0, 1]";
  if (!(detection_place_s >= 0.0)) return "tracker: detection_place_s must be >= 0";
  if (!(possible_keep_s >= 0.0)) return "tracker: possible_keep_s must be >= 0";
  return "";
}

double TrackerOptions::LongestLife_s() const {
  return std::max({max_hidden_s, face_keep_s, ego_hidden_keep_s, possible_updates ? possible_keep_s : 0.0});
}

void BusTracker::AlongHeading(Track* t) const {
  const int k = t->box.half_extent_m.x() >= t->box.half_extent_m.y() ? 0 : 1;  // the long axis
  Eigen::Vector2d u = t->box.axes.col(k).head<2>();
  if (!(u.norm() > 1e-6)) return;
  u.normalize();
  const Eigen::Matrix2d A = u * u.transpose();
  t->state.tail<2>() = A * t->state.tail<2>();
  const double lat = options_.lateral_speed_sigma_mps * options_.lateral_speed_sigma_mps;
  t->cov.bottomRightCorner<2, 2>() =
      A * t->cov.bottomRightCorner<2, 2>() * A + lat * (Eigen::Matrix2d::Identity() - A);
  t->cov.topRightCorner<2, 2>() = t->cov.topRightCorner<2, 2>() * A;
  t->cov.bottomLeftCorner<2, 2>() = t->cov.topRightCorner<2, 2>().transpose();
}

void BusTracker::PredictTrack(Track* t, double t_s) const {
  const double dt = t_s - t->time_s;
  if (dt <= 0.0) return;
  Eigen::Matrix4d F = Eigen::Matrix4d::Identity();
  F(0, 2) = F(1, 3) = dt;
  const double q = options_.accel_sigma_mps2 * options_.accel_sigma_mps2;
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
  for (int i = 0; i < 2; ++i) {
    Q(i, i) = q * dt * dt * dt / 3.0;
    Q(i, i + 2) = Q(i + 2, i) = q * dt * dt / 2.0;
    Q(i + 2, i + 2) = q * dt;
  }
  t->state = F * t->state;
  t->cov = F * t->cov * F.transpose() + Q;
  t->box.center_m.head<2>() = t->state.head<2>();
  t->time_s = t_s;
}

void BusTracker::Update(double t_s, const std::vector<BusMeasurement>& buses, const Look& look) {
  for (Track& t : tracks_) PredictTrack(&t, t_s);
  // Gating and global nearest-neighbour assignment.
  // Buses first; a possible bus only updates a confirmed track that no bus updates.
  std::vector<std::tuple<bool, double, size_t, size_t>> pairs;
  for (size_t i = 0; i < tracks_.size(); ++i) {
    for (size_t j = 0; j < buses.size(); ++j) {
      if (buses[j].possible && !(options_.possible_updates && tracks_[i].hits >= options_.face_confirm_hits)) continue;
      const double d = (buses[j].box.center_m.head<2>() - tracks_[i].state.head<2>()).norm();
      if (d <= options_.gate_m) pairs.emplace_back(buses[j].possible, d, i, j);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<bool> track_used(tracks_.size(), false), bus_used(buses.size(), false);
  for (const auto& [possible, d, i, j] : pairs) {
    if (track_used[i] || bus_used[j]) continue;
    track_used[i] = bus_used[j] = true;
    Track& t = tracks_[i];
    PredictTrack(&t, t_s + buses[j].time_offset_s);
    const Eigen::Matrix2d R = CentreCovariance(buses[j], options_.position_sigma_m);
    const Eigen::Matrix2d S = t.cov.topLeftCorner<2, 2>() + R;
    const Eigen::Matrix<double, 4, 2> K = t.cov.leftCols<2>() * S.inverse();
    t.state += K * (buses[j].box.center_m.head<2>() - t.state.head<2>());
    t.cov = (Eigen::Matrix4d::Identity() - K * Eigen::Matrix<double, 2, 4>::Identity()) * t.cov;
    if (t.state.tail<2>().norm() > options_.max_speed_mps) {
      t.state << buses[j].box.center_m.head<2>(), 0.0, 0.0;
      t.cov.setZero();
      t.cov.topLeftCorner<2, 2>() = R;
      t.cov.bottomRightCorner<2, 2>() = Eigen::Matrix2d::Identity() * options_.initial_speed_sigma_mps * options_.initial_speed_sigma_mps;
    }
    t.box = buses[j].box;
    if (options_.along_heading) AlongHeading(&t);
    t.box.center_m.head<2>() = t.state.head<2>();
    t.detected = buses[j].box;
    t.detected_s = t_s + buses[j].time_offset_s;
    t.last_seen_s = t_s;
    if (possible) {  // its face is seen where the track says: moved, kept as face-seen, not a detection
      t.last_face_s = t.last_possible_s = t_s;
      continue;
    }
    t.last_bus_s = t_s;
    ++t.hits;
  }
  // Tracks not detected as a bus: what do the rays into them say?
  std::vector<bool> gone(tracks_.size(), false), ego_hidden(tracks_.size(), false);
  for (size_t i = 0; i < tracks_.size(); ++i) {
    if (track_used[i]) continue;
    Track& held = tracks_[i];
    if (held.state.tail<2>().norm() < options_.rest_speed_mps) {
      held.state.tail<2>().setZero();
      held.cov.topRightCorner<2, 2>().setZero();
      held.cov.bottomLeftCorner<2, 2>().setZero();
    }
    if (!look) continue;
    const RayEvidence e = look(tracks_[i].box);
    const int reached = e.face + e.through;
    ego_hidden[i] = reached == 0 && e.probes > 0 && 2 * e.shadowed >= e.probes;
    if (e.through >= options_.min_through && e.through >= options_.through_fraction * reached) {
      gone[i] = true;
    } else if (e.face > 0) {
      tracks_[i].last_seen_s = t_s;
      if (e.face >= options_.face_min_points && e.face > (1.0 - options_.through_fraction) * reached) tracks_[i].last_face_s = t_s;
    }
  }
  size_t kept = 0;
  for (size_t i = 0; i < tracks_.size(); ++i) {
    const Track& t = tracks_[i];
    double hidden_s = options_.max_hidden_s;
    if (t.hits >= options_.face_confirm_hits && t_s - t.last_face_s <= options_.max_unseen_s) {
      hidden_s = std::max(hidden_s, options_.face_keep_s);
    }
    if (t.hits >= options_.face_confirm_hits && t_s - t.last_possible_s <= options_.max_unseen_s) {
      hidden_s = std::max(hidden_s, options_.possible_keep_s);
    }
    double unseen_s = options_.max_unseen_s;
    if (ego_hidden[i]) {  // behind the vehicle's own body
      unseen_s = std::max(unseen_s, options_.ego_hidden_keep_s);
      hidden_s = std::max(hidden_s, options_.ego_hidden_keep_s);
    }
    if (gone[i] || t_s - t.last_seen_s > unseen_s || t_s - t.last_bus_s > hidden_s) continue;
    tracks_[kept++] = t;
  }
  tracks_.resize(kept);
  // New tracks.
  for (size_t j = 0; j < buses.size(); ++j) {
    if (bus_used[j] || buses[j].possible) continue;
    Track t;
    t.id = next_id_++;
    t.state << buses[j].box.center_m.head<2>(), 0.0, 0.0;
    t.cov.setZero();
    t.cov.topLeftCorner<2, 2>() = CentreCovariance(buses[j], options_.position_sigma_m);
    t.cov.bottomRightCorner<2, 2>() = Eigen::Matrix2d::Identity() * options_.initial_speed_sigma_mps * options_.initial_speed_sigma_mps;
    t.time_s = t_s + buses[j].time_offset_s;
    t.box = buses[j].box;
    t.last_bus_s = t.last_seen_s = t_s;
    t.detected = buses[j].box;
    t.detected_s = t.time_s;
    t.hits = 1;
    tracks_.push_back(t);
  }
  // Two tracks of one bus: the one detected longer ago goes.
  if (options_.max_overlap > 0.0 && tracks_.size() > 1) {
    std::vector<bool> drop(tracks_.size(), false);
    for (size_t i = 0; i < tracks_.size(); ++i) {
      for (size_t j = i + 1; j < tracks_.size() && !drop[i]; ++j) {
        if (drop[j] || FootprintOverlap(tracks_[i].box, tracks_[j].box) < options_.max_overlap) continue;
        const Track &a = tracks_[i], &b = tracks_[j];
        const bool a_older = a.last_bus_s != b.last_bus_s ? a.last_bus_s < b.last_bus_s : a.hits < b.hits;
        drop[a_older ? i : j] = true;
      }
    }
    size_t n = 0;
    for (size_t i = 0; i < tracks_.size(); ++i) {
      if (!drop[i]) tracks_[n++] = tracks_[i];
    }
    tracks_.resize(n);
  }
}

std::vector<Box3> BusTracker::Predict(double t_s, std::vector<int>* ids) const {
  std::vector<Box3> out;
  if (ids != nullptr) ids->clear();
  for (const Track& t : tracks_) {
    const bool placed = options_.detection_place_s > 0.0 && std::abs(t_s - t.detected_s) <= options_.detection_place_s;
    Box3 b = placed ? t.detected : t.box;
    if (placed) {
      b.center_m.head<2>() += (t_s - t.detected_s) * t.state.tail<2>();
    } else {
      const double dt = std::max(0.0, t_s - t.time_s);
      b.center_m.head<2>() = t.state.head<2>() + dt * t.state.tail<2>();
    }
    out.push_back(b);
    if (ids != nullptr) ids->push_back(t.id);
  }
  return out;
}

}  // namespace skygraph::perception
