#include "apps/sim/scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "apps/sim/random.h"
#include "core/constants.h"

namespace skygraph::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPedestrianHalfSize_m = 0.25;
constexpr double kPedestrianHeight_m = 1.75;
constexpr double kPoleRadius_m = 0.12;
constexpr double kPoleHeight_m = 6.0;
constexpr double kTripodHalfSize_m = 0.3;    // a tripod stands on a 0.6 m square
constexpr double kTrafficStep_s = 0.2;       // overlaps of moving things are checked at this step
constexpr double kRouteExtension_m = 100.0;  // building rows continue beyond the route ends
constexpr double kCornerMargin_m = 5.0;      // extra room at a corner for the crossing street

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f", v);
  return buf;
}

// Slab test of a ray against a box. Returns the entry distance in
// (min_range, max_range], or infinity.
double RayBox(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double min_range, double max_range) {
  const double c = std::cos(b.yaw_rad), s = std::sin(b.yaw_rad);
  const double ox = o.x() - b.center_en.x(), oy = o.y() - b.center_en.y();
  const double lo[3] = {-b.half_length_m, -b.half_width_m, b.z_min_m};
  const double hi[3] = {b.half_length_m, b.half_width_m, b.z_max_m};
  const double po[3] = {c * ox + s * oy, -s * ox + c * oy, o.z()};
  const double pd[3] = {c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z()};
  double t0 = -kInf, t1 = kInf;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(pd[k]) < 1e-12) {
      if (po[k] < lo[k] || po[k] > hi[k]) return kInf;
      continue;
    }
    double ta = (lo[k] - po[k]) / pd[k], tb = (hi[k] - po[k]) / pd[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return kInf;
  }
  if (t0 <= min_range || t0 > max_range) return kInf;  // behind, inside, or too far
  return t0;
}

// Separating-axis test of two footprints (rectangles), strict: touching is no overlap.
bool FootprintsOverlap(const Box& a, const Box& b) {
  const Eigen::Vector2d axes[4] = {{std::cos(a.yaw_rad), std::sin(a.yaw_rad)},
                                   {-std::sin(a.yaw_rad), std::cos(a.yaw_rad)},
                                   {std::cos(b.yaw_rad), std::sin(b.yaw_rad)},
                                   {-std::sin(b.yaw_rad), std::cos(b.yaw_rad)}};
  const Eigen::Vector2d d = b.center_en - a.center_en;
  for (const Eigen::Vector2d& n : axes) {
    const double ra = a.half_length_m * std::abs(n.dot(axes[0])) + a.half_width_m * std::abs(n.dot(axes[1]));
    const double rb = b.half_length_m * std::abs(n.dot(axes[2])) + b.half_width_m * std::abs(n.dot(axes[3]));
    if (std::abs(n.dot(d)) >= ra + rb) return false;
  }
  return true;
}

// The footprint of a pole as a box (its bounding square).
Box PoleBox(const Cylinder& c) {
  Box b;
  b.kind = ObjectKind::kPole;
  b.center_en = c.center_en;
  b.half_length_m = c.radius_m;
  b.half_width_m = c.radius_m;
  b.z_max_m = c.z_max_m;
  return b;
}

// Outward unit normal (2D), centre offset along it and half extent along the face.
void FaceGeometry(const Box& b, int face, Eigen::Vector2d* normal, Eigen::Vector2d* center, Eigen::Vector2d* tangent,
                  double* half_extent) {
  const Eigen::Vector2d a(std::cos(b.yaw_rad), std::sin(b.yaw_rad));
  const Eigen::Vector2d n(-a.y(), a.x());
  switch (face) {
    case 0: *normal = a; *tangent = n; *half_extent = b.half_width_m; break;
    case 1: *normal = -a; *tangent = n; *half_extent = b.half_width_m; break;
    case 2: *normal = n; *tangent = a; *half_extent = b.half_length_m; break;
    default: *normal = -n; *tangent = a; *half_extent = b.half_length_m; break;
  }
  *center = b.center_en + *normal * ((face < 2) ? b.half_length_m : b.half_width_m);
}

}  // namespace

const char* ObjectKindName(ObjectKind kind) {
  switch (kind) {
    case ObjectKind::kBuilding: return "building";
    case ObjectKind::kBus: return "bus";
    case ObjectKind::kCar: return "car";
    case ObjectKind::kVan: return "van";
    case ObjectKind::kTruck: return "truck";
    case ObjectKind::kEgoCar: return "ego_car";
    case ObjectKind::kPedestrian: return "pedestrian";
    case ObjectKind::kPole: return "pole";
    case ObjectKind::kGround: return "ground";
  }
  return "?";
}

// ---------------------------------------------------------------------------
// Route and motion.

Route::Route(const std::vector<Eigen::Vector2d>& waypoints) : points_(waypoints) {
  if (points_.size() < 2) return;
  const size_t n = points_.size();
  // Tangent length of the arc at each waypoint (0 at the ends and where the route goes straight on).
  std::vector<double> tangent_m(n, 0.0), turn_rad(n, 0.0);
  for (size_t i = 1; i + 1 < n; ++i) {
    const Eigen::Vector2d a = points_[i] - points_[i - 1], b = points_[i + 1] - points_[i];
    const double turn = std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
    if (std::abs(turn) < 1e-9) continue;
    turn_rad[i] = turn;
    tangent_m[i] = kCornerRadius_m * std::tan(0.5 * std::abs(turn));
  }
  for (size_t i = 1; i + 1 < n; ++i) {  // at most half of each adjacent segment
    const double limit = 0.5 * std::min((points_[i] - points_[i - 1]).norm(), (points_[i + 1] - points_[i]).norm());
    tangent_m[i] = std::min(tangent_m[i], limit);
  }
  double along = 0.0;
  for (size_t k = 0; k + 1 < n; ++k) {
    const Eigen::Vector2d dir = (points_[k + 1] - points_[k]).normalized();
    Piece straight;
    straight.start_m = along;
    straight.start = points_[k] + dir * tangent_m[k];
    straight.dir = dir;
    straight.length_m = (points_[k + 1] - points_[k]).norm() - tangent_m[k] - tangent_m[k + 1];
    pieces_.push_back(straight);
    along += straight.length_m;
    if (tangent_m[k + 1] > 0.0) {
      const double radius = tangent_m[k + 1] / std::tan(0.5 * std::abs(turn_rad[k + 1]));
      Piece arc;
      arc.start_m = along;
      arc.start = points_[k + 1] - dir * tangent_m[k + 1];
      arc.dir = dir;
      arc.curvature = std::copysign(1.0 / radius, turn_rad[k + 1]);
      arc.length_m = radius * std::abs(turn_rad[k + 1]);
      pieces_.push_back(arc);
      along += arc.length_m;
    }
  }
}

RoutePose Route::At(double s) const {
  RoutePose pose;
  if (pieces_.empty()) return pose;
  // Beyond the ends the route continues straight (vehicles entering or leaving).
  size_t k = 0;
  while (k + 1 < pieces_.size() && s > pieces_[k].start_m + pieces_[k].length_m) ++k;
  const Piece& p = pieces_[k];  // straight beyond the ends: the first and last pieces are straight
  const double u = s - p.start_m;
  if (p.curvature == 0.0) {
    pose.tangent_en = p.dir;
    pose.position_en = p.start + u * p.dir;
  } else {
    const double phi = u * p.curvature;
    const Eigen::Vector2d left(-p.dir.y(), p.dir.x());
    pose.tangent_en = std::cos(phi) * p.dir + std::sin(phi) * left;
    pose.position_en = p.start + (std::sin(phi) * p.dir + (1.0 - std::cos(phi)) * left) / p.curvature;
  }
  pose.left_en = Eigen::Vector2d(-pose.tangent_en.y(), pose.tangent_en.x());
  return pose;
}

Motion::Motion(double start_along_m, double speed_mps, const std::vector<Stop>& stops, double acceleration_mps2,
               double duration_s)
    : start_m_(start_along_m), moving_(speed_mps != 0.0) {
  if (!moving_) return;
  const int n = static_cast<int>(std::ceil((duration_s + 2.0) / step_s_)) + 1;
  along_m_.resize(n);
  speed_mps_.resize(n);
  double s = start_along_m, v = speed_mps;
  for (int i = 0; i < n; ++i) {
    const double t = i * step_s_;
    along_m_[i] = s;
    speed_mps_[i] = v;
    double target = speed_mps;
    for (const Stop& st : stops) {
      if (t >= st.start_s && t < st.start_s + st.duration_s) target = 0.0;
    }
    const double dv = std::clamp(target - v, -acceleration_mps2 * step_s_, acceleration_mps2 * step_s_);  // either direction
    s += (v + 0.5 * dv) * step_s_;
    v += dv;
  }
}

double Motion::AlongAt(double t) const {
  if (!moving_) return start_m_;
  if (t < 0.0) return start_m_ + speed_mps_.front() * t;  // cruising before the scenario starts
  const double x = std::clamp(t / step_s_, 0.0, static_cast<double>(along_m_.size() - 1));
  const size_t i = std::min(static_cast<size_t>(x), along_m_.size() - 2);
  const double f = x - i;
  return along_m_[i] * (1.0 - f) + along_m_[i + 1] * f;
}

double Motion::SpeedAt(double t) const {
  if (!moving_) return 0.0;
  const double x = std::clamp(t / step_s_, 0.0, static_cast<double>(speed_mps_.size() - 1));
  const size_t i = std::min(static_cast<size_t>(x), speed_mps_.size() - 2);
  const double f = x - i;
  return speed_mps_[i] * (1.0 - f) + speed_mps_[i + 1] * f;
}

// ---------------------------------------------------------------------------
// Ray casting.

bool SceneSnapshot::Blocked(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_range,
                            const std::vector<ObjectKind>& kinds, int skip_box) const {
  for (size_t i = 0; i < boxes.size(); ++i) {
    if (static_cast<int>(i) == skip_box) continue;
    if (!kinds.empty() && std::find(kinds.begin(), kinds.end(), boxes[i].kind) == kinds.end()) continue;
    if (std::isfinite(RayBox(boxes[i], o, d, 0.0, max_range))) return true;
  }
  return false;
}

std::optional<SceneSnapshot::Hit> SceneSnapshot::Cast3d(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                                        double max_range, double min_range) const {
  Hit best{kInf, ObjectKind::kGround, -1};
  if (d.z() < 0.0) best.range_m = -o.z() / d.z();
  for (const Box& b : boxes) {
    const double t = RayBox(b, o, d, 0.0, max_range);
    if (t < best.range_m) best = Hit{t, b.kind, b.id};
  }
  for (const Cylinder& cyl : cylinders) {
    // Entry through the side of the vertical cylinder.
    const Eigen::Vector2d p = o.head<2>() - cyl.center_en;
    const double a = d.head<2>().squaredNorm(), bq = 2.0 * p.dot(d.head<2>());
    const double disc = bq * bq - 4.0 * a * (p.squaredNorm() - cyl.radius_m * cyl.radius_m);
    if (a < 1e-12 || disc < 0.0) continue;
    const double t = (-bq - std::sqrt(disc)) / (2.0 * a), z = o.z() + t * d.z();
    if (t > 0.0 && t <= max_range && z >= 0.0 && z <= cyl.z_max_m && t < best.range_m) {
      best = Hit{t, cyl.kind, cyl.id};
    }
  }
  // A surface nearer than min_range (the car's own roof) gives no return and hides what is behind it.
  if (!(best.range_m > min_range && best.range_m <= max_range)) return std::nullopt;
  return best;
}

int SceneSnapshot::NearestBlocker(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                  const std::vector<ObjectKind>& kinds) const {
  int best = -1;
  double best_t = kInf;
  for (size_t i = 0; i < boxes.size(); ++i) {
    if (std::find(kinds.begin(), kinds.end(), boxes[i].kind) == kinds.end()) continue;
    const double t = RayBox(boxes[i], o, d, 0.0, kInf);
    if (t < best_t) {
      best_t = t;
      best = static_cast<int>(i);
    }
  }
  return best;
}

// ---------------------------------------------------------------------------
// Scene.

Scene::Scene(const ScenarioOptions& options) : options_(options), route_(options.route) {
  Rng rng(options.seed, 0x5CE7E);
  // Building rows along every segment, interrupted at corners.
  const double corner_m =
      std::max(options.buildings_left.enabled ? options.buildings_left.facade_m : 0.0,
               options.buildings_right.enabled ? options.buildings_right.facade_m : 0.0) +
      kCornerMargin_m;
  int id = 0;
  for (int k = 0; k < route_.NumSegments(); ++k) {
    const Eigen::Vector2d p0 = route_.points()[k];
    const Eigen::Vector2d t = (route_.points()[k + 1] - p0).normalized();
    const Eigen::Vector2d left(-t.y(), t.x());
    const double length = (route_.points()[k + 1] - p0).norm();
    const double begin = k == 0 ? -kRouteExtension_m : corner_m;
    const double end = k + 1 == route_.NumSegments() ? length + kRouteExtension_m : length - corner_m;
    for (const BuildingRowSpec* row : {&options.buildings_left, &options.buildings_right}) {
      if (!row->enabled) continue;
      const double side = row == &options.buildings_left ? 1.0 : -1.0;
      double a = begin;
      while (a < end) {
        double len = row->block_length_m * rng.Uniform(0.7, 1.3);
        if (a + len > end) len = end - a;
        if (len < 5.0) break;
        Box b;
        b.kind = ObjectKind::kBuilding;
        b.id = id++;
        b.center_en = p0 + t * (a + 0.5 * len) + side * left * (row->facade_m + 0.5 * row->depth_m);
        b.yaw_rad = std::atan2(t.y(), t.x());
        b.half_length_m = 0.5 * len;
        b.half_width_m = 0.5 * row->depth_m;
        b.z_min_m = 0.0;
        b.z_max_m = rng.Uniform(row->min_height_m, row->max_height_m);
        b.reflective = true;
        buildings_.push_back(b);
        a += len + row->gap_m;
      }
    }
  }
  for (const BuildingSpec& spec : options.buildings) {
    const RoutePose pose = route_.At(0.5 * (spec.along_start_m + spec.along_end_m));
    Box b;
    b.kind = ObjectKind::kBuilding;
    b.id = id++;
    const double side = spec.left ? 1.0 : -1.0;
    b.center_en = pose.position_en + side * pose.left_en * (spec.facade_m + 0.5 * spec.depth_m);
    b.yaw_rad = std::atan2(pose.tangent_en.y(), pose.tangent_en.x());
    b.half_length_m = 0.5 * (spec.along_end_m - spec.along_start_m);
    b.half_width_m = 0.5 * spec.depth_m;
    b.z_max_m = spec.height_m;
    b.reflective = true;
    buildings_.push_back(b);
  }
  for (const VehicleSpec& v : options.vehicles) {
    movers_.push_back(Mover{v, Motion(v.along_m, v.speed_mps, v.stops, options.acceleration_mps2, options.duration_s),
                            VehicleSize(v.type, options), v.line});
  }
  rig_motion_ = Motion(options.rig_along_m, options.rig_speed_mps, options.rig_stops, options.acceleration_mps2,
                       options.duration_s);
  for (size_t i = 0; i < options.pedestrians.size(); ++i) {
    const PointSpec& p = options.pedestrians[i];
    const RoutePose pose = route_.At(p.along_m);
    Box b;
    b.kind = ObjectKind::kPedestrian;
    b.id = static_cast<int>(i);
    b.center_en = pose.position_en + p.lateral_m * pose.left_en;
    b.yaw_rad = std::atan2(pose.tangent_en.y(), pose.tangent_en.x()) + 0.5;
    b.half_length_m = kPedestrianHalfSize_m;
    b.half_width_m = 0.8 * kPedestrianHalfSize_m;
    b.z_max_m = kPedestrianHeight_m;
    pedestrians_.push_back(b);
  }
  for (size_t i = 0; i < options.poles.size(); ++i) {
    const PointSpec& p = options.poles[i];
    const RoutePose pose = route_.At(p.along_m);
    Cylinder c;
    c.id = static_cast<int>(i);
    c.center_en = pose.position_en + p.lateral_m * pose.left_en;
    c.radius_m = kPoleRadius_m;
    c.z_max_m = kPoleHeight_m;
    poles_.push_back(c);
  }
}

Box Scene::VehicleBox(const Mover& m, double t_s, int id) const {
  const RoutePose pose = route_.At(m.motion.AlongAt(t_s));
  Box b;
  switch (m.spec.type) {
    case VehicleType::kBus: b.kind = ObjectKind::kBus; break;
    case VehicleType::kCar: b.kind = ObjectKind::kCar; break;
    case VehicleType::kVan: b.kind = ObjectKind::kVan; break;
    case VehicleType::kTruck: b.kind = ObjectKind::kTruck; break;
  }
  b.id = id;
  b.center_en = pose.position_en + m.spec.lateral_m * pose.left_en;
  b.yaw_rad = std::atan2(pose.tangent_en.y(), pose.tangent_en.x());
  b.half_length_m = 0.5 * m.size_m.x();
  b.half_width_m = 0.5 * m.size_m.y();
  b.z_min_m = b.kind == ObjectKind::kBus || b.kind == ObjectKind::kTruck ? 0.3 : 0.15;
  b.z_max_m = m.size_m.z();
  b.reflective = b.kind == ObjectKind::kBus || b.kind == ObjectKind::kTruck;  // large flat metal sides
  return b;
}

bool Scene::OnRoute(const Mover& m, double t_s) const {
  const double s = m.motion.AlongAt(t_s);
  return s >= -0.5 * m.size_m.x() && s <= route_.length_m() + 0.5 * m.size_m.x();
}

bool Scene::VehiclesMove() const {
  for (const Mover& m : movers_) {
    if (m.motion.moving()) return true;
  }
  return false;
}

std::optional<Box> Scene::EgoCar(double t_s) const {
  if (!options_.rig_car) return std::nullopt;
  const RigState rig = Scene::Rig(t_s);
  const Eigen::Vector3d car = VehicleSize(VehicleType::kCar, options_);
  Box ego;
  ego.kind = ObjectKind::kEgoCar;
  ego.id = -1;
  ego.yaw_rad = kPi / 2.0 - rig.heading_rad;
  ego.center_en = rig.lidar_enu_m.head<2>() - options_.lidar_mount_x_m * rig.R_enu_lidar.col(0).head<2>();
  ego.half_length_m = 0.5 * car.x();
  ego.half_width_m = 0.5 * car.y();
  ego.z_min_m = 0.15;
  ego.z_max_m = car.z();
  return ego;
}

std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> Scene::EgoBoxInLidar(double margin_m) const {
  const std::optional<Box> ego = EgoCar(0.0);
  if (!ego) return std::nullopt;
  const Eigen::Vector3d half(ego->half_length_m + margin_m, ego->half_width_m + margin_m, 0.0);
  const Eigen::Vector3d centre(-options_.lidar_mount_x_m, 0.0, 0.0);
  Eigen::Vector3d lo = centre - half, hi = centre + half;
  lo.z() = ego->z_min_m - margin_m - options_.lidar_height_m;
  hi.z() = ego->z_max_m + margin_m - options_.lidar_height_m;
  return std::make_pair(lo, hi);
}

Box Scene::RigFootprint(double t_s) const {
  if (const std::optional<Box> ego = EgoCar(t_s)) return *ego;
  const RigState rig = Rig(t_s);
  Box tripod;
  tripod.kind = ObjectKind::kEgoCar;
  tripod.id = -1;
  tripod.center_en = rig.lidar_enu_m.head<2>();
  tripod.yaw_rad = kPi / 2.0 - rig.heading_rad;
  tripod.half_length_m = kTripodHalfSize_m;
  tripod.half_width_m = kTripodHalfSize_m;
  tripod.z_max_m = options_.lidar_height_m;
  return tripod;
}

SceneSnapshot Scene::At(double t_s) const {
  SceneSnapshot snap;
  snap.boxes = buildings_;
  for (size_t i = 0; i < movers_.size(); ++i) {
    if (OnRoute(movers_[i], t_s)) snap.boxes.push_back(VehicleBox(movers_[i], t_s, static_cast<int>(i)));
  }
  snap.boxes.insert(snap.boxes.end(), pedestrians_.begin(), pedestrians_.end());
  if (const std::optional<Box> ego = EgoCar(t_s)) snap.boxes.push_back(*ego);
  snap.cylinders = poles_;
  return snap;
}

SceneSnapshot Scene::StaticPart() const {
  SceneSnapshot snap;
  snap.boxes = buildings_;
  for (size_t i = 0; i < movers_.size(); ++i) {
    if (!movers_[i].motion.moving() && OnRoute(movers_[i], 0.0)) {
      snap.boxes.push_back(VehicleBox(movers_[i], 0.0, static_cast<int>(i)));
    }
  }
  snap.boxes.insert(snap.boxes.end(), pedestrians_.begin(), pedestrians_.end());
  snap.cylinders = poles_;
  return snap;
}

void Scene::MovingBoxes(double t_s, std::vector<Box>* boxes) const {
  boxes->clear();
  for (size_t i = 0; i < movers_.size(); ++i) {
    if (movers_[i].motion.moving() && OnRoute(movers_[i], t_s)) {
      boxes->push_back(VehicleBox(movers_[i], t_s, static_cast<int>(i)));
    }
  }
}

std::vector<VehicleState> Scene::Vehicles(double t_s) const {
  std::vector<VehicleState> out;
  for (size_t i = 0; i < movers_.size(); ++i) {
    if (!OnRoute(movers_[i], t_s)) continue;
    out.push_back(VehicleState{VehicleBox(movers_[i], t_s, static_cast<int>(i)), movers_[i].spec.type,
                               movers_[i].motion.SpeedAt(t_s)});
  }
  return out;
}

RigState Scene::Rig(double t_s) const {
  const RoutePose pose = route_.At(rig_motion_.AlongAt(t_s));
  RigState rig;
  const Eigen::Vector2d p = pose.position_en + options_.rig_lateral_m * pose.left_en;
  rig.lidar_enu_m = Eigen::Vector3d(p.x(), p.y(), options_.lidar_height_m);
  rig.R_enu_lidar.col(0) = Eigen::Vector3d(pose.tangent_en.x(), pose.tangent_en.y(), 0.0);
  rig.R_enu_lidar.col(1) = Eigen::Vector3d(pose.left_en.x(), pose.left_en.y(), 0.0);
  rig.R_enu_lidar.col(2) = Eigen::Vector3d::UnitZ();
  rig.heading_rad = std::atan2(pose.tangent_en.x(), pose.tangent_en.y());
  if (rig.heading_rad < 0.0) rig.heading_rad += 2.0 * kPi;
  rig.antenna_enu_m = rig.lidar_enu_m + rig.R_enu_lidar * options_.antenna_in_lidar_m;
  rig.speed_mps = rig_motion_.SpeedAt(t_s);
  return rig;
}

std::string Scene::CheckPlacement() const {
  const std::string src = options_.source;
  const auto where = [&](int line) { return src.empty() ? std::string() : src + ":" + std::to_string(line) + ": "; };
  const Box rig = RigFootprint(0.0);
  const std::string rig_name = options_.rig_car ? "the rig's car" : "the rig's tripod";
  const auto inside_building = [&](const Box& b) -> int {
    for (size_t i = 0; i < buildings_.size(); ++i) {
      if (FootprintsOverlap(buildings_[i], b)) return static_cast<int>(i);
    }
    return -1;
  };
  const auto describe = [&](int building) {
    const Box& b = buildings_[building];
    return "building block " + std::to_string(building) + " (footprint centre east " + Num(b.center_en.x()) +
           " m, north " + Num(b.center_en.y()) + " m, " + Num(2 * b.half_length_m) + " x " + Num(2 * b.half_width_m) +
           " m)";
  };
  for (const Mover& m : movers_) {
    if (!OnRoute(m, 0.0)) continue;  // enters later
    const Box b = VehicleBox(m, 0.0, 0);
    const std::string what = std::string("--vehicle=") + VehicleTypeName(m.spec.type) + " at along " +
                             Num(m.spec.along_m) + " m, lateral " + Num(m.spec.lateral_m) + " m";
    const int inside = inside_building(b);
    if (inside >= 0) return where(m.line) + what + ": the " + VehicleTypeName(m.spec.type) + " is inside " + describe(inside);
    if (FootprintsOverlap(b, rig)) return where(m.line) + what + ": overlaps " + rig_name;
  }
  for (size_t i = 0; i < pedestrians_.size(); ++i) {
    const int inside = inside_building(pedestrians_[i]);
    if (inside >= 0) return where(options_.pedestrians[i].line) + "--pedestrian: inside " + describe(inside);
  }
  for (size_t i = 0; i < poles_.size(); ++i) {
    const int inside = inside_building(PoleBox(poles_[i]));
    if (inside >= 0) return where(options_.poles[i].line) + "--pole: inside " + describe(inside);
  }
  const int rig_inside = inside_building(rig);
  if (rig_inside >= 0) {
    return options_.Where("rig_lateral_m") + rig_name + " (along " + Num(options_.rig_along_m) + " m, lateral " +
           Num(options_.rig_lateral_m) + " m) is inside " + describe(rig_inside);
  }
  const double last = rig_motion_.AlongAt(options_.duration_s);
  if (options_.rig_along_m < 0.0 || last > route_.length_m()) {
    return options_.Where("rig_speed_mps") + "the rig leaves the route (it is at along " + Num(last) +
           " m after duration_s, the route is " + Num(route_.length_m()) + " m long)";
  }
  return CheckTraffic();
}

std::string Scene::CheckTraffic() const {
  const std::string src = options_.source;
  const auto where = [&](int line) { return src.empty() ? std::string() : src + ":" + std::to_string(line) + ": "; };
  const std::string rig_name = options_.rig_car ? "the rig's car" : "the rig's tripod";
  const auto what = [&](const Mover& m) {
    return std::string("--vehicle=") + VehicleTypeName(m.spec.type) + " at along " + Num(m.spec.along_m) +
           " m, lateral " + Num(m.spec.lateral_m) + " m";
  };
  const auto at = [](double t) { return " at t = " + Num(t) + " s"; };
  std::vector<Box> obstacles = pedestrians_;  // what a vehicle must not drive through
  for (const Cylinder& c : poles_) obstacles.push_back(PoleBox(c));
  const int steps = static_cast<int>(std::floor(options_.duration_s / kTrafficStep_s + 1e-9));
  for (int k = 0; k <= steps; ++k) {
    const double t = k * kTrafficStep_s;
    const Box rig = RigFootprint(t);
    std::vector<std::pair<const Mover*, Box>> on;
    for (const Mover& m : movers_) {
      if (OnRoute(m, t)) on.emplace_back(&m, VehicleBox(m, t, 0));
    }
    for (size_t i = 0; i < on.size(); ++i) {
      const Mover& m = *on[i].first;
      if (FootprintsOverlap(on[i].second, rig)) return where(m.line) + what(m) + ": overlaps " + rig_name + at(t);
      for (size_t j = 0; j < i; ++j) {
        if (FootprintsOverlap(on[i].second, on[j].second)) {
          return where(m.line) + what(m) + ": overlaps the vehicle of line " + std::to_string(on[j].first->line) + at(t);
        }
      }
      for (const Box& o : obstacles) {
        if (FootprintsOverlap(on[i].second, o)) {
          return where(m.line) + what(m) + ": runs into the " + ObjectKindName(o.kind) + " " + std::to_string(o.id) + at(t);
        }
      }
    }
    for (const Box& o : obstacles) {
      if (FootprintsOverlap(rig, o)) {
        return options_.Where("rig_lateral_m") + rig_name + " overlaps the " + ObjectKindName(o.kind) + " " +
               std::to_string(o.id) + at(t);
      }
    }
  }
  return "";
}

std::optional<double> Scene::ExcessOnFace(const SceneSnapshot& snap, int box, int face, const Eigen::Vector3d& p,
                                          const Eigen::Vector3d& u) const {
  const Box& b = snap.boxes[box];
  Eigen::Vector2d n, c, tangent;
  double half = 0.0;
  FaceGeometry(b, face, &n, &c, &tangent, &half);
  const double d = (p.head<2>() - c).dot(n);  // antenna in front of the face
  const double nu = n.x() * u.x() + n.y() * u.y();
  if (d <= 0.0 || nu <= 1e-6) return std::nullopt;
  return 2.0 * d * nu;
}

std::optional<Reflection> Scene::FindReflection(const SceneSnapshot& snap, const Eigen::Vector3d& p,
                                                const Eigen::Vector3d& u) const {
  std::optional<Reflection> best;
  for (size_t i = 0; i < snap.boxes.size(); ++i) {
    const Box& b = snap.boxes[i];
    if (!b.reflective) continue;
    if ((b.center_en - p.head<2>()).norm() > 400.0) continue;
    for (int face = 0; face < 4; ++face) {
      Eigen::Vector2d n, c, tangent;
      double half = 0.0;
      FaceGeometry(b, face, &n, &c, &tangent, &half);
      const double d = (p.head<2>() - c).dot(n);
      const double nu = n.x() * u.x() + n.y() * u.y();
      if (d <= 0.0 || nu <= 1e-6) continue;
      const double excess = 2.0 * d * nu;
      if (best && excess >= best->excess_m) continue;
      // Specular point: the line from the antenna's mirror image towards the satellite meets the face.
      const Eigen::Vector3d n3(n.x(), n.y(), 0.0);
      const Eigen::Vector3d image = p - 2.0 * d * n3;
      const Eigen::Vector3d q = image + (d / nu) * u;
      const double along = (q.head<2>() - c).dot(tangent);
      if (std::abs(along) > half || q.z() < b.z_min_m || q.z() > b.z_max_m) continue;
      const Eigen::Vector3d q_off = q + 1e-3 * n3;
      if (snap.Blocked(q_off, u, kInf, {}, static_cast<int>(i))) continue;  // satellite -> facade
      const Eigen::Vector3d to_antenna = p - q_off;
      const double leg = to_antenna.norm();
      if (snap.Blocked(q_off, to_antenna / leg, leg, {}, static_cast<int>(i))) continue;  // facade -> antenna
      best = Reflection{static_cast<int>(i), face, excess, q};
    }
  }
  return best;
}

}  // namespace skygraph::sim
