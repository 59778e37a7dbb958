#include "perception/tracker.h"

#include <algorithm>
#include <cmath>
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

// The footprint of a box contains p (grown by margin)?
bool FootprintContains(const Box3& b, const Eigen::Vector2d& p, double margin_m) {
  const Eigen::Vector2d d = p - b.center_m.head<2>();
  const Eigen::Vector2d u = b.axes.col(0).head<2>().normalized(), v = b.axes.col(1).head<2>().normalized();
  return std::abs(d.dot(u)) <= b.half_extent_m.x() + margin_m && std::abs(d.dot(v)) <= b.half_extent_m.y() + margin_m;
}

}  // namespace

std::string TrackerOptions::Validate() const {
  if (!(gate_m > 0.0)) return "tracker: gate_m must be > 0";
  if (!(support_margin_m >= 0.0)) return "tracker: support_margin_m must be >= 0";
  if (!(max_unseen_s >= 0.0 && max_hidden_s >= max_unseen_s)) return "tracker: need 0 <= max_unseen_s <= max_hidden_s";
  if (!(accel_sigma_mps2 > 0.0 && position_sigma_m > 0.0 && initial_speed_sigma_mps > 0.0 && max_speed_mps > 0.0)) {
    return "tracker: accel_sigma_mps2, position_sigma_m, initial_speed_sigma_mps and max_speed_mps must be > 0";
  }
  return "";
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

void BusTracker::Update(double t_s, const std::vector<BusMeasurement>& buses, const std::vector<Box3>& others) {
  for (Track& t : tracks_) PredictTrack(&t, t_s);
  // Gating and global nearest-neighbour assignment.
  std::vector<std::tuple<double, size_t, size_t>> pairs;
  for (size_t i = 0; i < tracks_.size(); ++i) {
    for (size_t j = 0; j < buses.size(); ++j) {
      const double d = (buses[j].box.center_m.head<2>() - tracks_[i].state.head<2>()).norm();
      if (d <= options_.gate_m) pairs.emplace_back(d, i, j);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<bool> track_used(tracks_.size(), false), bus_used(buses.size(), false);
  for (const auto& [d, i, j] : pairs) {
    if (track_used[i] || bus_used[j]) continue;
    track_used[i] = bus_used[j] = true;
    Track& t = tracks_[i];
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
    t.box.center_m.head<2>() = t.state.head<2>();
    t.last_bus_s = t.last_seen_s = t_s;
    ++t.hits;
  }
  // Tracks not detected as a bus: supported by a cluster inside their footprint?
  for (size_t i = 0; i < tracks_.size(); ++i) {
    if (track_used[i]) continue;
    for (const Box3& o : others) {
      if (FootprintContains(tracks_[i].box, o.center_m.head<2>(), options_.support_margin_m)) {
        tracks_[i].last_seen_s = t_s;
        break;
      }
    }
  }
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                               [&](const Track& t) {
                                 return t_s - t.last_seen_s > options_.max_unseen_s ||
                                        t_s - t.last_bus_s > options_.max_hidden_s;
                               }),
                tracks_.end());
  // New tracks.
  for (size_t j = 0; j < buses.size(); ++j) {
    if (bus_used[j]) continue;
    Track t;
    t.id = next_id_++;
    t.state << buses[j].box.center_m.head<2>(), 0.0, 0.0;
    t.cov.setZero();
    t.cov.topLeftCorner<2, 2>() = CentreCovariance(buses[j], options_.position_sigma_m);
    t.cov.bottomRightCorner<2, 2>() = Eigen::Matrix2d::Identity() * options_.initial_speed_sigma_mps * options_.initial_speed_sigma_mps;
    t.time_s = t_s;
    t.box = buses[j].box;
    t.last_bus_s = t.last_seen_s = t_s;
    t.hits = 1;
    tracks_.push_back(t);
  }
}

std::vector<Box3> BusTracker::Predict(double t_s, std::vector<int>* ids) const {
  std::vector<Box3> out;
  if (ids != nullptr) ids->clear();
  for (const Track& t : tracks_) {
    Box3 b = t.box;
    const double dt = std::max(0.0, t_s - t.time_s);
    b.center_m.head<2>() = t.state.head<2>() + dt * t.state.tail<2>();
    out.push_back(b);
    if (ids != nullptr) ids->push_back(t.id);
  }
  return out;
}

}  // namespace skygraph::perception
