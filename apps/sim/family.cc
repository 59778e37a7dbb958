#include "apps/sim/family.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "apps/sim/random.h"
#include "apps/sim/scene.h"
#include "core/constants.h"

namespace skygraph::sim {
namespace {

constexpr uint64_t kFamilyStream = 0xFA417;
constexpr uint64_t kReceiverStream = 0xFA418;  // the receiver's draws: the scene's stay as they were
constexpr double kRouteBack_m = 300.0;       // the rig starts this far along the street (at the origin)
constexpr double kRouteAhead_m = 500.0;      // the street continues this far beyond it
constexpr double kMaxLateral_m = 11.0;       // vehicle centres stay within the carriageway, metres from the centre line
constexpr double kRoofMinHeight_m = 1.7;     // a car's LiDAR below this is on the front bumper
constexpr double kBumperMount_m = 2.45;      // ... this far ahead of the car's centre (its front at 2.3 m)
constexpr double kClearance_m = 0.2;         // between an occluder and what it stands between
constexpr int kAttempts = 30;                // draws of one object before it is left out

double Round(double x) { return std::round(x * 100.0) / 100.0; }

class Drawer {
 public:
  Drawer(const ScenarioOptions& family) : f_(family.family), s_(family), rng_(family.seed, kFamilyStream) {}

  Result<ScenarioOptions> Draw() {
    const uint64_t seed = s_.seed;
    s_.family = FamilyOptions();
    s_.source.clear();
    s_.lines.clear();
    s_.name += "_" + std::to_string(seed);
    s_.vehicles.clear();
    s_.pedestrians.clear();
    s_.poles.clear();
    s_.buildings.clear();
    s_.buildings_left = BuildingRowSpec();  // no buildings while the traffic is placed
    s_.buildings_right = BuildingRowSpec();
    s_.rig_stops.clear();
    s_.start_gps_tow_s = std::floor(rng_.Uniform(f_.start_gps_tow_s.min, f_.start_gps_tow_s.max));
    DrawStreet();
    DrawRig();
    DrawLidar();
    const int buses = Count(f_.buses);
    for (int i = 0; i < buses; ++i) DrawBus();
    for (int i = Count(f_.distractors); i > 0; --i) DrawTraffic(rng_.Uniform() < 0.5 ? VehicleType::kTruck : VehicleType::kVan);
    for (int i = Count(f_.cars); i > 0; --i) DrawTraffic(VehicleType::kCar);
    DrawBuildings();
    for (int i = Count(f_.pedestrians); i > 0; --i) DrawKerbside(false);
    for (int i = Count(f_.poles); i > 0; --i) DrawKerbside(true);
    DrawReceiver(seed);
    const std::string invalid = s_.Validate();
    if (!invalid.empty()) {
      return Result<ScenarioOptions>::Error("family seed " + std::to_string(seed) + ": the drawn scene is invalid: " +
                                            invalid);
    }
    return s_;
  }

 private:
  int Count(const Interval& r) {
    const int lo = static_cast<int>(r.min), hi = static_cast<int>(r.max);
    return std::min(hi, lo + static_cast<int>(std::floor(rng_.Uniform() * (hi - lo + 1))));
  }
  double Draw(const Interval& r) { return Round(rng_.Uniform(r.min, r.max)); }

  // The receiver's C/N0 fading, from its own stream.
  void DrawReceiver(uint64_t seed) {
    Rng receiver(seed, kReceiverStream);
    s_.cn0_fade_sigma_dbhz = Round(receiver.Uniform(f_.cn0_fade_sigma_dbhz.min, f_.cn0_fade_sigma_dbhz.max));
    s_.cn0_fade_time_s = Round(receiver.Uniform(f_.cn0_fade_time_s.min, f_.cn0_fade_time_s.max));
  }

  void DrawStreet() {
    const double heading = rng_.Uniform(0.0, 2.0 * kPi);  // clockwise from north
    const Eigen::Vector2d dir(std::sin(heading), std::cos(heading));
    const Eigen::Vector2d a = -kRouteBack_m * dir, b = kRouteAhead_m * dir;
    s_.route = {Eigen::Vector2d(Round(a.x()), Round(a.y())), Eigen::Vector2d(Round(b.x()), Round(b.y()))};
    s_.rig_along_m = kRouteBack_m;
  }

  void DrawRig() {
    const Eigen::Vector3d& w = f_.rig_weights;
    const double pick = rng_.Uniform() * w.sum();
    kind_ = pick < w.x() ? kTripod : (pick < w.x() + w.y() ? kParked : kMoving);
    s_.lidar_height_m = Draw(f_.lidar_height_m);
    s_.rig_car = kind_ != kTripod;
    s_.rig_speed_mps = 0.0;
    s_.lidar_mount_x_m = 0.0;
    if (kind_ == kTripod) {
      s_.antenna_in_lidar_m = Eigen::Vector3d(0.0, 0.0, 0.2);  // on the same stand
      s_.rig_lateral_m = Round(rng_.Uniform(-8.0, 9.0));
      rig_half_width_m_ = 0.3;
    } else {
      const double roof_m = VehicleSize(VehicleType::kCar, s_).z();
      if (s_.lidar_height_m >= kRoofMinHeight_m) {
        s_.antenna_in_lidar_m = Eigen::Vector3d(0.0, 0.0, 0.35);
      } else {
        s_.lidar_mount_x_m = kBumperMount_m;  // the antenna stays on the roof
        s_.antenna_in_lidar_m = Eigen::Vector3d(-kBumperMount_m, 0.0, Round(roof_m + 0.05 - s_.lidar_height_m));
      }
      s_.rig_lateral_m = Round(kind_ == kMoving ? rng_.Uniform(1.2, 5.0) : rng_.Uniform(1.2, 7.0));
      rig_half_width_m_ = 0.5 * VehicleSize(VehicleType::kCar, s_).y();
    }
    if (kind_ == kMoving) {
      s_.rig_speed_mps = Draw(f_.rig_speed_mps);
      if (rng_.Uniform() < f_.rig_stop_probability) {
        s_.rig_stops.push_back(Stop{Round(rng_.Uniform(2.0, 12.0)), Round(rng_.Uniform(2.0, 8.0))});
      }
    }
    rig_motion_ = Motion(s_.rig_along_m, s_.rig_speed_mps, s_.rig_stops, s_.acceleration_mps2, s_.duration_s);
  }

  void DrawLidar() {
    s_.lidar_clockwise = rng_.Uniform() < 0.5;
    s_.lidar_scan_start_azimuth_deg = std::round(rng_.Uniform(-180.0, 180.0) * 10.0) / 10.0;
    s_.lidar_time_field = rng_.Uniform() < f_.time_field_probability;
  }

  // Adds the vehicle when the scene stays possible (nothing overlaps at any time).
  bool TryAdd(const VehicleSpec& v) {
    s_.vehicles.push_back(v);
    if (Scene(s_).CheckPlacement().empty()) return true;
    s_.vehicles.pop_back();
    return false;
  }
  bool TryAdd(const PointSpec& p, bool pole) {
    std::vector<PointSpec>& list = pole ? s_.poles : s_.pedestrians;
    list.push_back(p);
    if (Scene(s_).CheckPlacement().empty()) return true;
    list.pop_back();
    return false;
  }

  // A vehicle of the given speed and stops whose centre is offset_m ahead
  // of the sensor at t_s.
  VehicleSpec Beside(VehicleType type, double lateral_m, double speed_mps, const std::vector<Stop>& stops, double t_s,
                     double offset_m) const {
    const Motion m(0.0, speed_mps, stops, s_.acceleration_mps2, s_.duration_s);
    VehicleSpec v;
    v.type = type;
    v.lateral_m = Round(lateral_m);
    v.speed_mps = speed_mps;
    v.stops = stops;
    v.along_m = Round(rig_motion_.AlongAt(t_s) + offset_m - m.AlongAt(t_s));
    return v;
  }

  void DrawBus() {
    const double width = s_.bus_size_m.y();
    const double rig_speed = s_.rig_speed_mps;
    std::vector<std::string> allowed;
    for (const std::string& b : f_.bus_behaviours) {
      // Being overtaken needs a rig faster than the bus by the smallest relative speed, the bus still moving.
      if (b == "overtaken" && rig_speed < f_.relative_speed_mps.min + 1.0) continue;
      allowed.push_back(b);
    }
    if (allowed.empty()) return;
    for (int attempt = 0; attempt < kAttempts; ++attempt) {
      const std::string behaviour = allowed[std::min(allowed.size() - 1, static_cast<size_t>(rng_.Uniform() * allowed.size()))];
      const double d = Draw(f_.bus_distance_m);
      const double side = rng_.Uniform() < 0.5 ? 1.0 : -1.0;
      const double lateral = s_.rig_lateral_m + side * (d + 0.5 * width);
      const double t_beside = rng_.Uniform(0.1 * s_.duration_s, 0.9 * s_.duration_s);
      const double offset = rng_.Uniform(-4.0, 4.0);
      double speed = 0.0;
      std::vector<Stop> stops;
      if (behaviour == "overtaking") {
        speed = Round(rig_speed + rng_.Uniform(f_.relative_speed_mps.min, f_.relative_speed_mps.max));
      } else if (behaviour == "overtaken") {
        speed = Round(rig_speed - rng_.Uniform(f_.relative_speed_mps.min, std::min(f_.relative_speed_mps.max, rig_speed - 1.0)));
      } else if (behaviour == "oncoming") {
        speed = -Round(rng_.Uniform(std::max(2.0, f_.relative_speed_mps.min), std::max(2.0, f_.relative_speed_mps.max)));
      } else if (behaviour == "stop_and_go") {
        speed = Round(rng_.Uniform(5.0, 10.0));
        const double start = Round(rng_.Uniform(0.05 * s_.duration_s, 0.6 * s_.duration_s));
        stops.push_back(Stop{start, Round(rng_.Uniform(3.0, 8.0))});
      }
      if (std::abs(lateral) > kMaxLateral_m) continue;
      // A stopping bus is beside the sensor in the middle of its stop.
      const double t = stops.empty() ? t_beside : stops[0].start_s + 0.5 * stops[0].duration_s;
      const VehicleSpec bus = Beside(VehicleType::kBus, lateral, speed, stops, t, offset);
      if (!TryAdd(bus)) continue;
      if (rng_.Uniform() < f_.occluder_probability) DrawOccluder(d, side, t);
      return;
    }
  }

  // Something standing between the sensor and a bus whose near face is d
  // metres to one side: at the sensor's place along the street at time t.
  void DrawOccluder(double d, double side, double t) {
    const double free = d - rig_half_width_m_ - 2.0 * kClearance_m;  // room across between the rig and the bus
    struct Choice {
      int what;  // 0 pedestrian, 1 pole, 2 car, 3 van
      double width_m;
    };
    std::vector<Choice> fits;
    for (const Choice& c : {Choice{0, 0.6}, Choice{1, 0.3}, Choice{2, VehicleSize(VehicleType::kCar, s_).y()},
                            Choice{3, VehicleSize(VehicleType::kVan, s_).y()}}) {
      if (c.width_m <= free) fits.push_back(c);
    }
    for (int attempt = 0; attempt < kAttempts && !fits.empty(); ++attempt) {
      const Choice c = fits[std::min(fits.size() - 1, static_cast<size_t>(rng_.Uniform() * fits.size()))];
      const double across = rig_half_width_m_ + kClearance_m + 0.5 * c.width_m + rng_.Uniform() * (free - c.width_m);
      const double lateral = Round(s_.rig_lateral_m + side * across);
      const double along = Round(rig_motion_.AlongAt(t) + rng_.Uniform(-3.0, 3.0));
      bool added = false;
      if (c.what <= 1) {
        added = TryAdd(PointSpec{along, lateral, 0}, c.what == 1);
      } else {
        VehicleSpec v;
        v.type = c.what == 2 ? VehicleType::kCar : VehicleType::kVan;
        v.along_m = along;
        v.lateral_m = lateral;
        added = TryAdd(v);
      }
      if (added) return;
    }
  }

  // A truck, van or car somewhere in the street: parked, or driving either way.
  void DrawTraffic(VehicleType type) {
    for (int attempt = 0; attempt < kAttempts; ++attempt) {
      const double lateral = rng_.Uniform(-kMaxLateral_m, kMaxLateral_m);
      const double t = rng_.Uniform(0.0, s_.duration_s);
      const double offset = rng_.Uniform(-25.0, 25.0);
      const double pick = rng_.Uniform();
      const double speed = pick < 0.4 ? 0.0 : Round((pick < 0.7 ? 1.0 : -1.0) * rng_.Uniform(2.0, 12.0));
      if (TryAdd(Beside(type, lateral, speed, {}, t, offset))) return;
    }
  }

  // The carriageway's edge on one side (left: +1): the outermost side of a
  // vehicle or the rig, at least 1 m from the centre line.
  double Edge(double side) const {
    double edge = std::max(1.0, side * s_.rig_lateral_m + rig_half_width_m_);
    for (const VehicleSpec& v : s_.vehicles) {
      edge = std::max(edge, side * v.lateral_m + 0.5 * VehicleSize(v.type, s_).y());
    }
    return edge;
  }

  void DrawBuildings() {
    for (const double side : {1.0, -1.0}) {
      kerb_[side > 0 ? 0 : 1] = Round(Edge(side) + 0.5);
      pavement_[side > 0 ? 0 : 1] = Draw(f_.pavement_m);
      BuildingRowSpec& row = side > 0 ? s_.buildings_left : s_.buildings_right;
      row = BuildingRowSpec();
      if (rng_.Uniform() < f_.open_side_probability) continue;
      row.enabled = true;
      row.facade_m = Round(kerb_[side > 0 ? 0 : 1] + pavement_[side > 0 ? 0 : 1]);
      const std::vector<Interval>& classes = f_.building_heights_m;
      const Interval& h = classes[std::min(classes.size() - 1, static_cast<size_t>(rng_.Uniform() * classes.size()))];
      row.min_height_m = Draw(h);
      row.max_height_m = Round(rng_.Uniform(row.min_height_m, h.max));
      row.block_length_m = Round(rng_.Uniform(15.0, 40.0));
      row.gap_m = Round(rng_.Uniform(0.0, 10.0));
      row.depth_m = Round(rng_.Uniform(12.0, 25.0));
    }
  }

  // A pedestrian on a pavement, or a pole at a kerb, near the rig's path.
  void DrawKerbside(bool pole) {
    const double first = rig_motion_.AlongAt(0.0) - 30.0, last = rig_motion_.AlongAt(s_.duration_s) + 30.0;
    for (int attempt = 0; attempt < kAttempts; ++attempt) {
      const int k = rng_.Uniform() < 0.5 ? 0 : 1;
      const double side = k == 0 ? 1.0 : -1.0;
      const double across = pole ? kerb_[k] + 0.3 : kerb_[k] + rng_.Uniform(0.3, pavement_[k] - 0.3);
      if (TryAdd(PointSpec{Round(rng_.Uniform(first, last)), Round(side * across), 0}, pole)) return;
    }
  }

  enum RigKind { kTripod, kParked, kMoving };
  const FamilyOptions f_;
  ScenarioOptions s_;
  Rng rng_;
  RigKind kind_ = kTripod;
  double rig_half_width_m_ = 0.0;
  Motion rig_motion_;
  double kerb_[2] = {0.0, 0.0};      // left, right: metres from the centre line
  double pavement_[2] = {0.0, 0.0};  // kerb to facade
};

}  // namespace

Result<ScenarioOptions> DrawScenario(const ScenarioOptions& options) {
  if (!options.family.enabled) return options;
  const std::string invalid = options.Validate();
  if (!invalid.empty()) return Result<ScenarioOptions>::Error(invalid);
  return Drawer(options).Draw();
}

}  // namespace skygraph::sim
