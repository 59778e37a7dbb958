#include "apps/sim/lidar.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/constants.h"

namespace skygraph::sim {

struct LidarScanner::Solid {
  bool cylinder = false;
  double cx = 0.0, cy = 0.0;   // footprint centre, ENU metres
  double c = 1.0, s = 0.0;     // cos, sin of the box's yaw
  double hl = 0.0, hw = 0.0;   // half length, half width (cylinder: radius in hl)
  double z0 = 0.0, z1 = 0.0;   // bottom, top above the ground, metres
  ObjectKind kind = ObjectKind::kBuilding;
  int id = 0;
};

struct LidarScanner::Cut {
  double s0, s1;  // horizontal distances along the column where its plane is inside the solid, metres
  double z0, z1;
  ObjectKind kind;
  int id;
};

struct LidarScanner::Hit {
  float range_m;  // +inf: no surface within the maximum range
  ObjectKind kind;
  int id;
};

namespace {

constexpr float kNoHit = std::numeric_limits<float>::infinity();

// Typical reflectivity returned per surface (0-255 scale of the HDL-32E).
float IntensityOf(ObjectKind kind) {
  switch (kind) {
    case ObjectKind::kGround: return 8.0f;  // asphalt
    case ObjectKind::kBuilding: return 40.0f;
    case ObjectKind::kBus: return 70.0f;
    case ObjectKind::kTruck: return 60.0f;
    case ObjectKind::kCar:
    case ObjectKind::kVan:
    case ObjectKind::kEgoCar: return 55.0f;
    case ObjectKind::kPedestrian: return 25.0f;
    case ObjectKind::kPole: return 90.0f;
  }
  return 30.0f;
}

double WrapPi(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a < 0.0) a += 2.0 * kPi;
  return a - kPi;
}

// Appends the solids of boxes (and cylinders) whose footprint comes within
// reach_m of origin.
template <typename Solid>
void AddSolids(const std::vector<Box>& boxes, const std::vector<Cylinder>& cylinders, const Eigen::Vector2d& origin,
               double reach_m, std::vector<Solid>* out) {
  for (const Box& b : boxes) {
    if ((b.center_en - origin).norm() - (b.half_length_m + b.half_width_m) > reach_m) continue;
    Solid s;
    s.cx = b.center_en.x();
    s.cy = b.center_en.y();
    s.c = std::cos(b.yaw_rad);
    s.s = std::sin(b.yaw_rad);
    s.hl = b.half_length_m;
    s.hw = b.half_width_m;
    s.z0 = b.z_min_m;
    s.z1 = b.z_max_m;
    s.kind = b.kind;
    s.id = b.id;
    out->push_back(s);
  }
  for (const Cylinder& c : cylinders) {
    if ((c.center_en - origin).norm() - c.radius_m > reach_m) continue;
    Solid s;
    s.cylinder = true;
    s.cx = c.center_en.x();
    s.cy = c.center_en.y();
    s.hl = c.radius_m;
    s.z0 = 0.0;
    s.z1 = c.z_max_m;
    s.kind = c.kind;
    s.id = c.id;
    out->push_back(s);
  }
}

}  // namespace

double Hdl32BeamElevation_rad(int beam) {
  return (kHdl32LowestBeam_deg + (kHdl32HighestBeam_deg - kHdl32LowestBeam_deg) * beam / (kHdl32Beams - 1)) *
         kDegToRad;
}

std::string LidarOptions::Validate() const {
  if (!(azimuth_step_deg >= 0.05 && azimuth_step_deg <= 5.0)) return "lidar: azimuth_step_deg must be in [0.05, 5]";
  if (!(max_range_m > min_range_m && min_range_m >= 0.0)) return "lidar: need 0 <= min_range_m < max_range_m";
  if (!(noise_m >= 0.0)) return "lidar: noise_m must be >= 0";
  if (!(rate_hz > 0.0 && rate_hz <= 20.0)) return "lidar: rate_hz must be in (0, 20]";
  if (!(std::abs(scan_start_azimuth_deg) <= 360.0)) return "lidar: scan_start_azimuth_deg must be within +-360";
  return "";
}

LidarOptions LidarOptionsOf(const ScenarioOptions& o) {
  LidarOptions lo;
  lo.azimuth_step_deg = o.lidar_azimuth_step_deg;
  lo.max_range_m = o.lidar_max_range_m;
  lo.min_range_m = o.lidar_min_range_m;
  lo.noise_m = o.lidar_noise_m;
  lo.rate_hz = o.lidar_rate_hz;
  lo.clockwise = o.lidar_clockwise;
  lo.scan_start_azimuth_deg = o.lidar_scan_start_azimuth_deg;
  lo.distortion = o.lidar_distortion;
  return lo;
}

int LidarOptions::Columns() const { return static_cast<int>(std::lround(360.0 / azimuth_step_deg)); }

double LidarOptions::ColumnAzimuth_rad(int column) const {
  const double turned = 2.0 * kPi * column / Columns();
  return WrapPi(scan_start_azimuth_deg * kDegToRad + (clockwise ? -turned : turned));
}

double LidarOptions::ColumnTime_s(int column) const {
  return distortion ? (static_cast<double>(column) / Columns() - 0.5) / rate_hz : 0.0;
}

LidarScanner::LidarScanner(const Scene& scene, const LidarOptions& options) : scene_(scene), options_(options) {
  for (int b = 0; b < kHdl32Beams; ++b) {
    const double el = Hdl32BeamElevation_rad(b);
    beam_tan_.push_back(std::tan(el));
    beam_sec_.push_back(1.0 / std::cos(el));
  }
  const int columns = options_.Columns();
  beam_dir_.resize(static_cast<size_t>(columns) * kHdl32Beams);
  for (int c = 0; c < columns; ++c) {
    const double az = options_.ColumnAzimuth_rad(c);
    for (int b = 0; b < kHdl32Beams; ++b) {
      const double el = Hdl32BeamElevation_rad(b);
      beam_dir_[static_cast<size_t>(c) * kHdl32Beams + b] =
          Eigen::Vector3f(static_cast<float>(std::cos(el) * std::cos(az)), static_cast<float>(std::cos(el) * std::sin(az)),
                          static_cast<float>(std::sin(el)));
    }
  }

  // The rig's car in the LiDAR frame (it moves with the sensor): one cast of each ray against it alone.
  if (const std::optional<Box> ego = scene_.EgoCar(0.0)) {
    const RigState rig = scene_.Rig(0.0);
    Box local = *ego;
    const Eigen::Vector2d d = ego->center_en - rig.lidar_enu_m.head<2>();
    local.center_en = Eigen::Vector2d(rig.R_enu_lidar.col(0).head<2>().dot(d), rig.R_enu_lidar.col(1).head<2>().dot(d));
    local.yaw_rad = 0.0;
    std::vector<Solid> car;
    AddSolids(std::vector<Box>{local}, {}, Eigen::Vector2d::Zero(), options_.max_range_m, &car);
    std::vector<Hit> hits(kHdl32Beams);
    std::vector<int> unused(static_cast<size_t>(scene_.NumVehicles()), 0);
    std::vector<float> mask(beam_dir_.size());  // ego_range_m_ stays empty while the mask is cast
    for (int c = 0; c < columns; ++c) {
      const double az = options_.ColumnAzimuth_rad(c);
      CastColumn(car, c, Eigen::Vector2d::Zero(), Eigen::Vector2d(std::cos(az), std::sin(az)), rig.lidar_enu_m.z(), false,
                 hits.data(), &unused);
      for (int b = 0; b < kHdl32Beams; ++b) mask[static_cast<size_t>(c) * kHdl32Beams + b] = hits[b].range_m;
    }
    ego_range_m_ = std::move(mask);
  }
}

LidarScanner::~LidarScanner() = default;

void LidarScanner::CastColumn(const std::vector<Solid>& solids, int column, const Eigen::Vector2d& origin,
                              const Eigen::Vector2d& dir, double height_m, bool ground, Hit* hits,
                              std::vector<int>* silhouette) {
  const double max_range = options_.max_range_m;
  cuts_.clear();
  for (const Solid& o : solids) {
    const double px = origin.x() - o.cx, py = origin.y() - o.cy;
    double s0, s1;
    if (o.cylinder) {
      const double b = px * dir.x() + py * dir.y();  // half the linear coefficient (|dir| = 1)
      const double disc = b * b - (px * px + py * py - o.hl * o.hl);
      if (disc < 0.0) continue;
      const double r = std::sqrt(disc);
      s0 = -b - r;
      s1 = -b + r;
    } else {
      // Slabs in the box's frame.
      const double lx = o.c * px + o.s * py, ly = -o.s * px + o.c * py;
      const double dx = o.c * dir.x() + o.s * dir.y(), dy = -o.s * dir.x() + o.c * dir.y();
      s0 = -std::numeric_limits<double>::infinity();
      s1 = std::numeric_limits<double>::infinity();
      const double pos[2] = {lx, ly}, d[2] = {dx, dy}, half[2] = {o.hl, o.hw};
      bool miss = false;
      for (int k = 0; k < 2 && !miss; ++k) {
        if (std::abs(d[k]) < 1e-12) {
          miss = std::abs(pos[k]) > half[k];
          continue;
        }
        double ta = (-half[k] - pos[k]) / d[k], tb = (half[k] - pos[k]) / d[k];
        if (ta > tb) std::swap(ta, tb);
        s0 = std::max(s0, ta);
        s1 = std::min(s1, tb);
        miss = s0 > s1;
      }
      if (miss) continue;
    }
    if (s1 <= 0.0 || s0 > max_range) continue;  // behind the sensor or out of reach
    cuts_.push_back(Cut{s0, s1, o.z0, o.z1, o.kind, o.id});
  }
  for (int b = 0; b < kHdl32Beams; ++b) {
    const double tan_el = beam_tan_[b], sec_el = beam_sec_[b];
    const float ego = ego_range_m_.empty() ? kNoHit : ego_range_m_[static_cast<size_t>(column) * kHdl32Beams + b];
    Hit best{kNoHit, ObjectKind::kGround, -1};
    if (ground && tan_el < 0.0) {
      const double r = height_m / -tan_el * sec_el;
      if (r <= max_range) best.range_m = static_cast<float>(r);
    }
    if (ego < best.range_m) best = Hit{ego, ObjectKind::kEgoCar, -1};
    for (const Cut& cut : cuts_) {
      double lo = cut.s0, hi = cut.s1;
      if (std::abs(tan_el) < 1e-12) {
        if (height_m < cut.z0 || height_m > cut.z1) continue;
      } else {
        double za = (cut.z0 - height_m) / tan_el, zb = (cut.z1 - height_m) / tan_el;
        if (za > zb) std::swap(za, zb);
        lo = std::max(lo, za);
        hi = std::min(hi, zb);
      }
      if (lo > hi || lo <= 0.0) continue;  // misses, or the sensor is inside
      const double r = lo * sec_el;
      if (r > max_range) continue;
      if (IsVehicle(cut.kind) && r < ego) ++(*silhouette)[cut.id];
      if (r < best.range_m) best = Hit{static_cast<float>(r), cut.kind, cut.id};
    }
    hits[b] = best;
  }
}

void LidarScanner::Emit(int column, const Hit* hits, double time_s) {
  for (int b = 0; b < kHdl32Beams; ++b) {
    const Hit& h = hits[b];
    if (!(h.range_m <= options_.max_range_m) || h.range_m <= options_.min_range_m) continue;
    out_.dir_lidar.push_back(beam_dir_[static_cast<size_t>(column) * kHdl32Beams + b]);
    out_.range_m.push_back(h.range_m);
    out_.time_s.push_back(static_cast<float>(time_s));
    out_.ring.push_back(static_cast<uint16_t>(b));
    out_.kind.push_back(h.kind);
    out_.id.push_back(h.id);
    if (IsVehicle(h.kind)) ++out_.vehicle_points[h.id];
  }
}

const LidarReturns& LidarScanner::Scan(double t_mid_s) {
  if (cached_all_) return out_;
  const int columns = options_.Columns();
  const size_t vehicles = static_cast<size_t>(scene_.NumVehicles());
  for (auto* v : {&out_.range_m, &out_.time_s}) v->clear();  // keep the buffers' capacity
  out_.dir_lidar.clear();
  out_.ring.clear();
  out_.kind.clear();
  out_.id.clear();
  out_.vehicle_points.assign(vehicles, 0);
  // Reach of a turn: the maximum range plus how far the rig moves in it.
  const RigState first = scene_.Rig(t_mid_s + options_.ColumnTime_s(0));
  const RigState mid = scene_.Rig(t_mid_s);
  const RigState last = scene_.Rig(t_mid_s + options_.ColumnTime_s(columns - 1));
  const double reach_m = options_.max_range_m + (last.lidar_enu_m - first.lidar_enu_m).norm() + 1.0;
  const auto column_dir = [](const RigState& rig, double az) {
    const Eigen::Vector2d x = rig.R_enu_lidar.col(0).head<2>(), y = rig.R_enu_lidar.col(1).head<2>();
    return Eigen::Vector2d(std::cos(az) * x + std::sin(az) * y);
  };
  Hit hits[kHdl32Beams];
  std::vector<Solid> moving_solids;
  double moving_time = std::numeric_limits<double>::quiet_NaN();
  const auto moving_at = [&](double t, const Eigen::Vector2d& origin) {
    if (t == moving_time) return;  // the same instant as the previous column (distortion off)
    moving_time = t;
    scene_.MovingBoxes(t, &moving_);
    moving_solids.clear();
    AddSolids(moving_, {}, origin, options_.max_range_m, &moving_solids);
  };

  if (!scene_.RigMoves()) {
    const double h = mid.lidar_enu_m.z();
    const Eigen::Vector2d origin = mid.lidar_enu_m.head<2>();
    if (!static_cast_done_) {
      const SceneSnapshot fixed = scene_.StaticPart();
      solids_.clear();
      AddSolids(fixed.boxes, fixed.cylinders, origin, options_.max_range_m, &solids_);
      static_hits_.resize(static_cast<size_t>(columns) * kHdl32Beams);
      static_silhouette_.assign(vehicles, 0);
      for (int c = 0; c < columns; ++c) {
        CastColumn(solids_, c, origin, column_dir(mid, options_.ColumnAzimuth_rad(c)), h, true,
                   &static_hits_[static_cast<size_t>(c) * kHdl32Beams], &static_silhouette_);
      }
      static_cast_done_ = true;
    }
    out_.vehicle_silhouette = static_silhouette_;
    if (!scene_.VehiclesMove()) {
      for (int c = 0; c < columns; ++c) Emit(c, &static_hits_[static_cast<size_t>(c) * kHdl32Beams], options_.ColumnTime_s(c));
      cached_all_ = true;  // the same scan at every time
      return out_;
    }
    for (int c = 0; c < columns; ++c) {
      const double t = t_mid_s + options_.ColumnTime_s(c);
      moving_at(t, origin);
      CastColumn(moving_solids, c, origin, column_dir(mid, options_.ColumnAzimuth_rad(c)), h, false, hits,
                 &out_.vehicle_silhouette);
      const Hit* fixed = &static_hits_[static_cast<size_t>(c) * kHdl32Beams];
      for (int b = 0; b < kHdl32Beams; ++b) {
        if (fixed[b].range_m <= hits[b].range_m) hits[b] = fixed[b];
      }
      Emit(c, hits, options_.ColumnTime_s(c));
    }
    return out_;
  }

  // The rig moves: every column from where the rig is at its time.
  const SceneSnapshot fixed = scene_.StaticPart();
  solids_.clear();
  AddSolids(fixed.boxes, fixed.cylinders, mid.lidar_enu_m.head<2>(), reach_m, &solids_);
  out_.vehicle_silhouette.assign(vehicles, 0);
  for (int c = 0; c < columns; ++c) {
    const double t = t_mid_s + options_.ColumnTime_s(c);
    const RigState rig = options_.distortion ? scene_.Rig(t) : mid;
    const Eigen::Vector2d origin = rig.lidar_enu_m.head<2>();
    const Eigen::Vector2d dir = column_dir(rig, options_.ColumnAzimuth_rad(c));
    moving_at(t, origin);
    CastColumn(solids_, c, origin, dir, rig.lidar_enu_m.z(), true, hits, &out_.vehicle_silhouette);
    Hit more[kHdl32Beams];
    CastColumn(moving_solids, c, origin, dir, rig.lidar_enu_m.z(), false, more, &out_.vehicle_silhouette);
    for (int b = 0; b < kHdl32Beams; ++b) {
      if (more[b].range_m < hits[b].range_m) hits[b] = more[b];
    }
    Emit(c, hits, options_.ColumnTime_s(c));
  }
  return out_;
}

void NoisyScan(const LidarReturns& r, double noise_m, bool with_time, Rng* rng, perception::Scan* scan) {
  const size_t n = r.range_m.size();
  scan->points.resize(n);
  scan->intensity.resize(n);
  for (size_t i = 0; i < n; i += 2) {
    double a = 0.0, b = 0.0;
    rng->NormalPair(&a, &b);
    scan->points[i] = (r.range_m[i] + static_cast<float>(noise_m * a)) * r.dir_lidar[i];
    scan->intensity[i] = IntensityOf(r.kind[i]);
    if (i + 1 < n) {
      scan->points[i + 1] = (r.range_m[i + 1] + static_cast<float>(noise_m * b)) * r.dir_lidar[i + 1];
      scan->intensity[i + 1] = IntensityOf(r.kind[i + 1]);
    }
  }
  scan->ring = r.ring;
  if (with_time) scan->time_s = r.time_s;
  else scan->time_s.clear();
}

}  // namespace skygraph::sim
