#include "apps/sim/simulator.h"

#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdarg>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <sstream>

#include "apps/sim/constellation.h"
#include "apps/sim/family.h"
#include "apps/sim/lidar.h"
#include "apps/sim/random.h"
#include "apps/sim/scene.h"
#include "core/atmosphere.h"
#include "core/constants.h"
#include "core/geodesy.h"
#include "core/rinex_nav.h"
#include "core/rinex_writer.h"
#include "core/file_util.h"
#include "perception/scan_io.h"

namespace skygraph::sim {
namespace {

constexpr double kGpsChip_m = kSpeedOfLight_mps / 1.023e6;  // GPS C/A, Galileo E1 (BOC(1,1) at 1.023 Mcps)
constexpr double kBdsChip_m = kSpeedOfLight_mps / 2.046e6;  // BeiDou B1I
constexpr double kTenMcpsChip_m = kSpeedOfLight_mps / 10.23e6;  // GPS L5, Galileo E5a, BeiDou B3I
constexpr double kDopplerStep_s = 0.05;                       // half-step of the numerical range rate
constexpr double kEgoBoxMargin_m = 0.1;                       // rig.flags' ego box: the car grown by this
constexpr double kMovingSpeed_mps = 0.05;                     // objects.csv: faster than this is moving

// A CSV file of the log with its header line.
Result<std::unique_ptr<OutputFile>> OpenCsv(const std::string& path, const char* header) {
  auto f = OutputFile::Open(path);
  if (f.ok()) {
    std::fputs(header, f.value()->get());
    std::fputc('\n', f.value()->get());
  }
  return f;
}

struct SignalPlan {
  GnssSystem system;
  const char* code;  // RINEX 3.04 attribute
  Band band;
  double frequency_hz;
  double chip_m;
};

SignalPlan PlanOf(GnssSystem s) {
  switch (s) {
    case GnssSystem::kBeidou: return {s, "2I", Band::kB1I, kFreqB1I_hz, kBdsChip_m};
    case GnssSystem::kGalileo: return {s, "1C", Band::kL1, kFreqL1_hz, kGpsChip_m};
    default: return {s, "1C", Band::kL1, kFreqL1_hz, kGpsChip_m};
  }
}

// The second code (--second_frequency): GPS L2C (chip 293 m), Galileo E5a
// and BeiDou B3I (10.23 Mcps); its C/N0 differs from the first signal's by
// cn0_offset_db (L2C 1.5 dB weaker than L1 C/A, E5a's pilot+data 3 dB
// stronger than E1, B3I as B1I).
struct SecondPlan {
  const char* code;
  Band band;
  double frequency_hz;
  double chip_m;
  double cn0_offset_db;
};

SecondPlan SecondPlanOf(GnssSystem s) {
  switch (s) {
    case GnssSystem::kBeidou: return {"6I", Band::kB3I, kFreqB3I_hz, kTenMcpsChip_m, 0.0};
    case GnssSystem::kGalileo: return {"5Q", Band::kL5, kFreqL5_hz, kTenMcpsChip_m, 3.0};
    default: return {"2L", Band::kL2, kFreqL2_hz, kGpsChip_m, -1.5};
  }
}

// Group delay of the tracked signal (ICD): GPS L1 TGD, Galileo E1 BGD(E5b/E1)
// for I/NAV (E5a/E1 for F/NAV), BeiDou B1I TGD1. Seconds.
double GroupDelay_s(const KeplerEphemeris& eph) {
  switch (eph.sat.system()) {
    case GnssSystem::kGalileo: return (eph.data_source & kGalFnavE5a) ? eph.tgd_s[0] : eph.tgd_s[1];
    default: return eph.tgd_s[0];
  }
}

// Group delay of the second code, relative to the broadcast clock: GPS L2C
// (f_L1/f_L2)^2 TGD (IS-GPS-200, ISC_L2C taken as 0), Galileo E5a
// T_E1 - (1 - (f_E1/f_E5a)^2) BGD(E5a/E1) with T_E1 as above (OS SIS ICD
// 5.1.5), BeiDou B3I 0 (the reference of the clock). Seconds.
double SecondGroupDelay_s(const KeplerEphemeris& eph) {
  switch (eph.sat.system()) {
    case GnssSystem::kGalileo: {
      const double gamma_a = (kFreqL1_hz / kFreqL5_hz) * (kFreqL1_hz / kFreqL5_hz);
      return GroupDelay_s(eph) - (1.0 - gamma_a) * eph.tgd_s[0];
    }
    case GnssSystem::kBeidou: return 0.0;
    default: return (kFreqL1_hz / kFreqL2_hz) * (kFreqL1_hz / kFreqL2_hz) * eph.tgd_s[0];
  }
}

// Light-time solution: the satellite state at emission, rotated into the
// ECEF frame of reception (the same rotation as core/measurement.cc).
struct Geometry {
  double range_m = 0.0;
  Eigen::Vector3d sat_rx_frame_m = Eigen::Vector3d::Zero();
  double clock_s = 0.0;       // satellite clock incl. relativity at emission
  double clock_drift_sps = 0.0;
};

// At most five iterations; once the light time repeats itself exactly, the
// remaining ones would compute the same numbers again and are left out (the
// contraction is ~1e-5 an iteration: the fixed point is reached in 3-4).
Geometry LightTime(const KeplerEphemeris& eph, GpsTime t_receive, const Eigen::Vector3d& rx) {
  Geometry g;
  double tau = 0.075;
  for (int it = 0; it < 5; ++it) {
    const SatState st = ComputeKeplerState(eph, t_receive - tau);
    const double a = kOmegaEarthGps_radps * tau;
    const double ca = std::cos(a), sa = std::sin(a);
    const Eigen::Vector3d& p = st.pos_ecef_m;
    g.sat_rx_frame_m = Eigen::Vector3d(ca * p.x() + sa * p.y(), -sa * p.x() + ca * p.y(), p.z());
    g.range_m = (g.sat_rx_frame_m - rx).norm();
    g.clock_s = st.clock_bias_s;
    g.clock_drift_sps = st.clock_drift_sps;
    const double next = g.range_m / kSpeedOfLight_mps;
    if (next == tau) break;
    tau = next;
  }
  return g;
}

// A satellite this far below the elevation mask at the reception time is
// below it whatever its light time (which moves it by well under 0.01 deg):
// it is passed over without the light-time solution.
constexpr double kQuickMaskMargin_rad = 2.0 * kDegToRad;

// Code tracking error of a direct signal with one reflection of relative
// amplitude alpha and excess path delta: narrow-correlator envelope
// (spacing d chips) modulated by the relative carrier phase (docs/simulator.md).
double MultipathCodeError_m(double alpha, double delta_m, double phase_rad, double chip_m, double spacing_chips) {
  const double half_d = 0.5 * spacing_chips * chip_m;
  double envelope;
  if (delta_m <= half_d) envelope = delta_m;
  else if (delta_m <= chip_m - half_d) envelope = half_d;
  else if (delta_m <= chip_m + half_d) envelope = half_d * (chip_m + half_d - delta_m) / (2.0 * half_d);
  else envelope = 0.0;
  const double c = std::cos(phase_rad);
  return alpha * envelope * c / (1.0 + alpha * c);
}

struct SatConstants {
  double sisre_m = 0.0;
  double cn0_offset_dbhz = 0.0;
  double ambiguity_cycles = 0.0;
};

// rig.flags (docs/log_format.md "rig.flags: what our tools add"): the
// antenna and the heading at the start, the LiDAR model and mount, the car's
// own footprint (none for a tripod), and the turn of a raw scan.
Status WriteRigFlags(const ScenarioOptions& o, const Scene& scene, const std::string& path) {
  auto f = OutputFile::Open(path);
  if (!f.ok()) return f.status();
  std::FILE* out = f.value()->get();
  std::fprintf(out, "# rig of the simulated log (skygraph_simulate, scenario %s)\n", o.name.c_str());
  std::fprintf(out, "--antenna_in_lidar_m=%.4f,%.4f,%.4f\n", o.antenna_in_lidar_m.x(), o.antenna_in_lidar_m.y(),
               o.antenna_in_lidar_m.z());
  std::fprintf(out, "--static_heading_deg=%.4f\n", scene.Rig(0.0).heading_rad * kRadToDeg);
  std::fprintf(out, "--lidar_model=HDL-32E\n");
  std::fprintf(out, "--lidar_height_m=%.3f\n", o.lidar_height_m);
  if (const auto ego = scene.EgoBoxInLidar(kEgoBoxMargin_m)) {
    std::fprintf(out, "--ego_box_m=%.3f,%.3f,%.3f,%.3f,%.3f,%.3f\n", ego->first.x(), ego->first.y(), ego->first.z(),
                 ego->second.x(), ego->second.y(), ego->second.z());
  }
  std::fprintf(out, "--lidar_rate_hz=%g\n", o.lidar_rate_hz);
  if (o.lidar_distortion) {  // raw scans: the turn gives each point's time (docs/log_format.md)
    std::fprintf(out, "--lidar_rotation=%s\n", o.lidar_clockwise ? "cw" : "ccw");
    std::fprintf(out, "--lidar_scan_start_azimuth_deg=%g\n", o.lidar_scan_start_azimuth_deg);
  }
  return f.value()->Close();
}

// One row of sim/objects.csv: a vehicle at a scan's time (the middle of the
// turn), in the LiDAR frame of that time (docs/simulator.md).
struct ObjectTruth {
  int id = 0;
  VehicleType type = VehicleType::kCar;
  Eigen::Vector3d center_lidar_m = Eigen::Vector3d::Zero();
  double yaw_lidar_rad = 0.0;  // of the length axis, in (-pi/2, pi/2]
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();  // length, width, height of the body (ground clearance excluded)
  int visible_points = 0;
  double distance_m = 0.0;     // sensor to the nearest point of the footprint, horizontal
  bool moving = false;
  double occluded_fraction = 0.0;
  bool end_on = false;
  // The part of it that the scan's points cover, in the vehicle's own frame
  // at the index time (each point moved back by the vehicle's motion since):
  // extent along its length axis, and the highest point above the road.
  // NaN without points.
  double visible_length_m = std::numeric_limits<double>::quiet_NaN();
  double visible_top_m = std::numeric_limits<double>::quiet_NaN();
};

// The vehicles' velocity: their motion over this step after the index time.
constexpr double kVelocityStep_s = 0.01;

// Horizontal angle at p between the directions to a and b, radians.
double AngleBetween(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d u = a - p, v = b - p;
  return std::atan2(std::abs(u.x() * v.y() - u.y() * v.x()), u.dot(v));
}

std::vector<ObjectTruth> VehiclesInScan(const Scene& scene, const RigState& rig, const LidarReturns& returns,
                                        double t_s, double max_range_m) {
  std::vector<ObjectTruth> out;
  const double lidar_yaw = std::atan2(rig.R_enu_lidar(1, 0), rig.R_enu_lidar(0, 0));
  // Each vehicle's points in ENU, from the rig's pose at the point's own time
  // (the columns share a time: one pose per column).
  // Per vehicle id (as LidarReturns::vehicle_points): its box now, its
  // velocity, and the extent of its points.
  const std::vector<VehicleState> now = scene.Vehicles(t_s);
  const std::vector<VehicleState> soon = scene.Vehicles(t_s + kVelocityStep_s);
  struct Extent {
    const Box* box = nullptr;
    Eigen::Vector2d vel = Eigen::Vector2d::Zero();
    double a_lo = std::numeric_limits<double>::infinity(), a_hi = -a_lo, top = -a_lo;
  };
  std::vector<Extent> extent(returns.vehicle_points.size());
  for (size_t k = 0; k < now.size() && k < soon.size(); ++k) {
    const Box& b = now[k].box;
    if (b.id < 0 || static_cast<size_t>(b.id) >= extent.size()) continue;
    extent[b.id].box = &b;
    extent[b.id].vel = (soon[k].box.center_en - b.center_en) / kVelocityStep_s;
  }
  RigState at = rig;
  float at_time = std::numeric_limits<float>::quiet_NaN();
  for (size_t i = 0; i < returns.id.size(); ++i) {
    if (!IsVehicle(returns.kind[i]) || returns.id[i] < 0 || static_cast<size_t>(returns.id[i]) >= extent.size()) {
      continue;
    }
    Extent& e = extent[returns.id[i]];
    if (e.box == nullptr) continue;
    if (!(returns.time_s[i] == at_time)) {
      at_time = returns.time_s[i];
      at = scene.Rig(t_s + at_time);
    }
    const Box& b = *e.box;
    const Eigen::Vector3d p = at.lidar_enu_m + at.R_enu_lidar * (returns.dir_lidar[i].cast<double>() * returns.range_m[i]);
    const Eigen::Vector2d q = p.head<2>() - e.vel * at_time - b.center_en;
    const double a = std::cos(b.yaw_rad) * q.x() + std::sin(b.yaw_rad) * q.y();
    e.a_lo = std::min(e.a_lo, a);
    e.a_hi = std::max(e.a_hi, a);
    e.top = std::max(e.top, p.z());
  }
  for (const VehicleState& v : now) {
    const Box& b = v.box;
    // The sensor in the vehicle's frame (a along its length, l across).
    const Eigen::Vector2d d = rig.lidar_enu_m.head<2>() - b.center_en;
    const double a = std::cos(b.yaw_rad) * d.x() + std::sin(b.yaw_rad) * d.y();
    const double l = -std::sin(b.yaw_rad) * d.x() + std::cos(b.yaw_rad) * d.y();
    ObjectTruth t;
    t.distance_m = std::hypot(std::max(std::abs(a) - b.half_length_m, 0.0), std::max(std::abs(l) - b.half_width_m, 0.0));
    if (t.distance_m > max_range_m) continue;
    t.id = b.id;
    t.type = v.type;
    const Eigen::Vector3d c_enu(b.center_en.x(), b.center_en.y(), 0.5 * (b.z_min_m + b.z_max_m));
    t.center_lidar_m = rig.R_enu_lidar.transpose() * (c_enu - rig.lidar_enu_m);
    t.yaw_lidar_rad = std::remainder(b.yaw_rad - lidar_yaw, kPi);
    if (t.yaw_lidar_rad <= -kPi / 2.0) t.yaw_lidar_rad += kPi;
    t.size_m = Eigen::Vector3d(2.0 * b.half_length_m, 2.0 * b.half_width_m, b.z_max_m - b.z_min_m);
    t.visible_points = returns.vehicle_points[b.id];
    t.moving = std::abs(v.speed_mps) > kMovingSpeed_mps;
    const int silhouette = returns.vehicle_silhouette[b.id];
    t.occluded_fraction = silhouette > 0 ? static_cast<double>(silhouette - t.visible_points) / silhouette : 0.0;
    // End-on: the sensor is beyond an end face (|a| > L/2) and that end face
    // spans a wider horizontal angle than the side face it can also see
    // (none when |l| <= W/2).
    if (std::abs(a) > b.half_length_m) {
      const Eigen::Vector2d p(a, l);
      const double ae = std::copysign(b.half_length_m, a), ls = std::copysign(b.half_width_m, l);
      const double end = AngleBetween(p, {ae, -b.half_width_m}, {ae, b.half_width_m});
      const double side = std::abs(l) > b.half_width_m
                              ? AngleBetween(p, {-b.half_length_m, ls}, {b.half_length_m, ls})
                              : 0.0;
      t.end_on = end > side;
    }
    if (b.id >= 0 && static_cast<size_t>(b.id) < extent.size() && extent[b.id].a_hi >= extent[b.id].a_lo) {
      t.visible_length_m = extent[b.id].a_hi - extent[b.id].a_lo;
      t.visible_top_m = extent[b.id].top;
    }
    out.push_back(t);
  }
  return out;
}

std::string Fmt(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string Fmt(const char* format, ...) {
  char buffer[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buffer, sizeof(buffer), format, args);
  va_end(args);
  return buffer;
}

// "%.2f", or "" for NaN.
std::string OptionalMetres(double v) { return std::isnan(v) ? std::string() : Fmt("%.2f", v); }

}  // namespace

std::string SimulationReport::Summary() const {
  return Fmt("%d epochs, %d scans, %d observations: %d LOS (%d with multipath), %d NLOS behind buildings, %d NLOS "
             "behind buses (blocked.csv rows; mean excess %.1f m), %d NLOS behind other vehicles, %d blocked signals "
             "not received; max NLOS excess %.1f m; %.2f s",
             epochs, scans, satellite_epochs, los, multipath, nlos_building, nlos_bus, mean_nlos_bus_excess_m,
             nlos_vehicle, absent, max_nlos_excess_m, time_s);
}

Result<SimulationReport> SimulateLog(const ScenarioOptions& options, const std::string& out_dir,
                                     const ProgressOptions& progress) {
  using Clock = std::chrono::steady_clock;
  const auto t_start = Clock::now();
  auto drawn = DrawScenario(options);  // a family's scene; any other scenario as it is
  if (!drawn.ok()) return drawn.status();
  const ScenarioOptions& o = drawn.value();
  const std::string invalid = o.Validate();
  if (!invalid.empty()) return Result<SimulationReport>::Error(invalid);
  for (const char* sub : {"", "/gnss", "/lidar", "/sim"}) {
    if (!MakeDirs(out_dir + sub)) {
      return Result<SimulationReport>::Error(out_dir + sub + ": cannot create the directory");
    }
  }
  std::array<bool, kNumSystems> enabled{};
  {
    std::stringstream ss(o.systems);
    std::string s;
    while (std::getline(ss, s, ',')) {
      if (!s.empty()) enabled[static_cast<int>(*SystemFromLetter(s[0]))] = true;
    }
  }
  const GpsTime start(o.start_gps_week, o.start_gps_tow_s);

  // Navigation data: synthetic or a real file, written as RINEX 3.04 and read
  // back, so that the simulation uses exactly what the solvers will read.
  NavData source;
  if (o.nav.empty()) {
    ConstellationOptions c;
    c.gps = enabled[static_cast<int>(GnssSystem::kGps)];
    c.beidou = enabled[static_cast<int>(GnssSystem::kBeidou)];
    c.galileo = enabled[static_cast<int>(GnssSystem::kGalileo)];
    c.seed = o.seed;
    c.begin = start;
    c.duration_s = o.duration_s;
    source = BuildSyntheticConstellation(c);
  } else {
    const Status st = ReadRinexNav(o.nav, &source);
    if (!st.ok()) return Result<SimulationReport>::Error(o.Where("nav") + "--nav: " + st.message());
  }
  const std::string nav_path = out_dir + "/gnss/nav.rnx";
  RinexNavWriterOptions nav_options;
  nav_options.comments = {"skygraph_simulate scenario " + o.name, o.nav.empty() ? "synthetic constellation"
                                                                                 : "from " + o.nav};
  Status st = WriteRinexNav(nav_path, source, nav_options);
  if (!st.ok()) return st;
  NavData nav;
  st = ReadRinexNav(nav_path, &nav);
  if (!st.ok()) return st;

  std::vector<SatId> sats;
  for (GnssSystem sys : {GnssSystem::kGps, GnssSystem::kGalileo, GnssSystem::kBeidou}) {
    if (!enabled[static_cast<int>(sys)]) continue;
    for (int prn = 1; prn <= 63; ++prn) {
      if (!nav.kepler(SatId(sys, prn)).empty()) sats.emplace_back(sys, prn);
    }
  }
  if (sats.empty()) {
    return Result<SimulationReport>::Error(o.Where("nav") + "no ephemeris of the systems " + o.systems);
  }
  if (!o.nav.empty()) {
    // A real navigation file must cover the scenario's time, else no signal could be made.
    int usable = 0;
    for (const SatId& s : sats) usable += nav.ComputeState(s, start, EphemerisSelectionOptions{}).ok();
    if (usable < 4) {
      const KeplerEphemeris& e = nav.kepler(sats.front()).front();
      return Result<SimulationReport>::Error(
          o.Where("nav") + "--nav " + o.nav + ": only " + std::to_string(usable) +
          " satellites have a usable ephemeris at the scenario start (GPS week " + std::to_string(start.week()) +
          ", " + std::to_string(start.tow_s()) + " s); the file's first ephemeris is of week " +
          std::to_string(e.toe.week()) + ", " + std::to_string(e.toe.tow_s()) +
          " s: set start_gps_week and start_gps_tow_s inside its span");
    }
  }

  const Scene scene(o);
  const Llh origin_llh{o.origin_lat_deg * kDegToRad, o.origin_lon_deg * kDegToRad, o.ground_height_m};
  const Eigen::Vector3d origin_ecef = LlhToEcef(origin_llh);
  const Eigen::Matrix3d r_scene_ecef = RotationEnuFromEcef(origin_llh);  // the scene's ENU frame
  const EphemerisSelectionOptions selection;
  TroposphereOptions true_weather;
  true_weather.relative_humidity = o.tropo_humidity;
  true_weather.sea_level_temperature_c = o.tropo_temperature_c;
  true_weather.sea_level_pressure_hpa = o.tropo_pressure_hpa;

  Rng sat_rng(o.seed, 1), noise_rng(o.seed, 2), lidar_rng(o.seed, 3), clock_rng(o.seed, 4);
  Rng second_rng(o.seed, 5);  // noise of the second code: the first signal's draws stay as they were
  Rng fade_rng(o.seed, 6);    // C/N0 fading: the other draws stay as they were
  std::map<SatId, double> fade_dbhz;  // per satellite, the fading's present value
  std::map<SatId, SatConstants> constants;
  for (const SatId& s : sats) {
    SatConstants c;
    c.sisre_m = sat_rng.Normal(o.sisre_m);
    c.cn0_offset_dbhz = sat_rng.Normal(o.cn0_sat_sigma_dbhz);
    c.ambiguity_cycles = std::round(sat_rng.Uniform(-5e6, 5e6));
    constants[s] = c;
  }
  const double iono_scale = o.iono_truth_scale * (1.0 + sat_rng.Normal(o.iono_error_fraction));

  // Output files.
  RinexObsWriterOptions obs_options;
  obs_options.signal.fill("");
  for (GnssSystem sys : {GnssSystem::kGps, GnssSystem::kGalileo, GnssSystem::kBeidou}) {
    if (!enabled[static_cast<int>(sys)]) continue;
    obs_options.signal[static_cast<int>(sys)] = PlanOf(sys).code;
    if (o.second_frequency) obs_options.second_signal[static_cast<int>(sys)] = SecondPlanOf(sys).code;
  }
  obs_options.marker_name = o.name;
  obs_options.interval_s = 1.0 / o.gnss_rate_hz;
  obs_options.approx_position_ecef_m = EnuToEcef(scene.Rig(0.0).antenna_enu_m, origin_ecef);
  obs_options.comments = {"skygraph_simulate scenario " + o.name + " seed " + std::to_string(o.seed)};
  auto obs_writer = RinexObsWriter::Open(out_dir + "/gnss/obs.rnx", obs_options, start);
  if (!obs_writer.ok()) return obs_writer.status();
  auto truth_csv = OpenCsv(out_dir + "/truth.csv", "gps_week,gps_tow_s,lat_deg,lon_deg,height_m");
  auto pose_csv = OpenCsv(out_dir + "/pose.csv", "gps_week,gps_tow_s,roll_deg,pitch_deg,heading_deg");
  auto blocked_csv = OpenCsv(out_dir + "/blocked.csv", "gps_week,gps_tow_s,sat");
  auto signals_csv = OpenCsv(out_dir + "/sim/signals.csv",
                                   "gps_week,gps_tow_s,sat,azimuth_deg,elevation_deg,state,blocker,reflector,excess_m,"
                                   "code_error_m,cn0_dbhz,pseudorange_error_m,blocker_id");
  std::unique_ptr<OutputFile> index_csv;
  if (o.lidar) {
    auto idx = OpenCsv(out_dir + "/lidar/index.csv", "gps_week,gps_tow_s,file");
    if (!idx.ok()) return idx.status();
    index_csv = std::move(idx.value());
  }
  for (auto* r : {&truth_csv, &pose_csv, &blocked_csv, &signals_csv}) {
    if (!r->ok()) return r->status();
  }
  st = WriteRigFlags(o, scene, out_dir + "/rig.flags");
  if (!st.ok()) return st;
  {
    auto f = OutputFile::Open(out_dir + "/sim/scenario.flags");
    if (!f.ok()) return f.status();
    std::fprintf(f.value()->get(), "# effective settings of the simulation\n%s", o.ToFlags().c_str());
    st = f.value()->Close();
    if (!st.ok()) return st;
  }

  SimulationReport report;
  double bus_excess_sum = 0.0;
  const int num_epochs = static_cast<int>(std::floor(o.duration_s * o.gnss_rate_hz + 1e-9));
  const double dt = 1.0 / o.gnss_rate_hz;
  double clock_bias_s = o.clock_bias_s, clock_drift_sps = o.clock_drift_sps;

  ProgressBar epoch_bar("simulate", "epochs", progress);
  for (int k = 0; k < num_epochs; ++k) {
    epoch_bar.Update(k, num_epochs);
    const GpsTime tag = start + k * dt;  // receiver time tag
    const GpsTime t_true = tag - clock_bias_s;
    const double t_rel = t_true - start;
    const RigState rig = scene.Rig(t_rel);
    const SceneSnapshot snap = scene.At(t_rel);
    const SceneSnapshot snap_m = scene.At(t_rel - kDopplerStep_s), snap_p = scene.At(t_rel + kDopplerStep_s);
    const Eigen::Vector3d ant_enu = rig.antenna_enu_m;
    const Eigen::Vector3d ant_m = scene.Rig(t_rel - kDopplerStep_s).antenna_enu_m;
    const Eigen::Vector3d ant_p = scene.Rig(t_rel + kDopplerStep_s).antenna_enu_m;
    const Eigen::Vector3d rx = EnuToEcef(ant_enu, origin_ecef);
    const Eigen::Vector3d rx_m = EnuToEcef(ant_m, origin_ecef), rx_p = EnuToEcef(ant_p, origin_ecef);
    const Llh llh = EcefToLlh(rx);
    const Eigen::Matrix3d r_enu_ecef = RotationEnuFromEcef(llh);

    // C/N0 fading of every satellite (tracked or not, so that the draws do
    // not depend on the sky): x' = a x + sqrt(1 - a^2) sigma w, a = exp(-dt / tau).
    if (o.cn0_fade_sigma_dbhz > 0.0) {
      const double a = std::exp(-dt / o.cn0_fade_time_s);
      for (const SatId& sat : sats) {
        const double w = fade_rng.Normal(o.cn0_fade_sigma_dbhz);
        const auto it = fade_dbhz.find(sat);
        if (it == fade_dbhz.end()) fade_dbhz[sat] = w;
        else it->second = a * it->second + std::sqrt(1.0 - a * a) * w;
      }
    }

    ObsEpoch epoch;
    epoch.time = tag;
    for (const SatId& sat : sats) {
      const KeplerEphemeris* eph = nav.SelectKepler(sat, t_true - 0.075, selection);
      if (eph == nullptr) continue;
      const Eigen::Vector3d quick_m = ComputeKeplerState(*eph, t_true - 0.075).pos_ecef_m;
      if (AzElFromEnu(r_enu_ecef * (quick_m - rx)).elevation_rad <
          o.min_elevation_deg * kDegToRad - kQuickMaskMargin_rad) {
        continue;
      }
      const Geometry g = LightTime(*eph, t_true, rx);
      // Azimuth/elevation in the antenna's local frame (as the solvers see
      // it); the direction in the scene's frame (ENU at the origin) for rays.
      const AzEl azel = AzElFromEnu(r_enu_ecef * (g.sat_rx_frame_m - rx));
      const Eigen::Vector3d u_enu = (r_scene_ecef * (g.sat_rx_frame_m - rx)).normalized();
      if (azel.elevation_rad < o.min_elevation_deg * kDegToRad) continue;
      const SignalPlan plan = PlanOf(sat.system());
      const double lambda = kSpeedOfLight_mps / plan.frequency_hz;
      const SatConstants& sc = constants[sat];

      // Line of sight: what the straight ray to the satellite passes.
      const unsigned hit = snap.BlockingKinds(ant_enu, u_enu, 1e9);
      const bool by_building = hit & KindBit(ObjectKind::kBuilding);
      const bool by_bus = hit & KindBit(ObjectKind::kBus);
      const bool by_vehicle = hit & (KindBit(ObjectKind::kCar) | KindBit(ObjectKind::kVan) | KindBit(ObjectKind::kTruck));
      const bool blocked = by_building || by_bus || by_vehicle;
      const double sin_el = std::sin(azel.elevation_rad);
      double cn0 = o.cn0_horizon_dbhz + (o.cn0_zenith_dbhz - o.cn0_horizon_dbhz) * std::sqrt(std::max(sin_el, 0.0)) +
                   sc.cn0_offset_dbhz;
      double excess_m = 0.0, code_error_m = 0.0, phase_error_m = 0.0;
      double excess_rate_mps = 0.0;
      std::string reflector = "";
      const char* state = "los";
      const char* blocker = by_bus ? "bus" : (by_building ? "building" : (by_vehicle ? "vehicle" : ""));
      // The id of the nearest box of the blocking kind (a bus: its vehicle id, as in sim/objects.csv).
      int blocker_id = -1;
      if (blocked) {
        const std::vector<ObjectKind> kinds =
            by_bus ? std::vector<ObjectKind>{ObjectKind::kBus}
                   : (by_building ? std::vector<ObjectKind>{ObjectKind::kBuilding}
                                  : std::vector<ObjectKind>{ObjectKind::kCar, ObjectKind::kVan, ObjectKind::kTruck});
        blocker_id = snap.boxes[snap.NearestBlocker(ant_enu, u_enu, kinds)].id;
      }
      std::optional<Reflection> refl;
      if (blocked || azel.elevation_rad < o.multipath_max_elevation_deg * kDegToRad) {
        refl = scene.FindReflection(snap, ant_enu, u_enu);
      }
      const auto excess_rate = [&](const Reflection& r) {
        const Eigen::Vector3d um =
            (r_scene_ecef * (LightTime(*eph, t_true - kDopplerStep_s, rx_m).sat_rx_frame_m - rx_m)).normalized();
        const Eigen::Vector3d up =
            (r_scene_ecef * (LightTime(*eph, t_true + kDopplerStep_s, rx_p).sat_rx_frame_m - rx_p)).normalized();
        if (r.box >= static_cast<int>(snap_m.boxes.size()) || r.box >= static_cast<int>(snap_p.boxes.size())) return 0.0;
        const auto em = scene.ExcessOnFace(snap_m, r.box, r.face, ant_m, um);
        const auto ep = scene.ExcessOnFace(snap_p, r.box, r.face, ant_p, up);
        return em && ep ? (*ep - *em) / (2.0 * kDopplerStep_s) : 0.0;
      };
      if (blocked) {
        if (!refl) {
          ++report.absent;
          std::fprintf(signals_csv.value()->get(), "%d,%.3f,%s,%.3f,%.3f,absent,%s,,,,,,%d\n", tag.week(), tag.tow_s(),
                       sat.ToString().c_str(), azel.azimuth_rad * kRadToDeg, azel.elevation_rad * kRadToDeg, blocker,
                       blocker_id);
          continue;
        }
        // NLOS (Hsu 2018): only the reflected signal arrives; the code and
        // the carrier are late by the excess path of the mirror geometry.
        excess_m = refl->excess_m;
        code_error_m = excess_m;
        phase_error_m = excess_m;
        excess_rate_mps = excess_rate(*refl);
        cn0 -= o.reflection_loss_db;
        state = by_bus ? "nlos_bus" : (by_building ? "nlos_building" : "nlos_vehicle");
      } else if (azel.elevation_rad < o.multipath_max_elevation_deg * kDegToRad) {
        // Direct signal plus one reflection (a facade when one reflects it,
        // else the ground): DLL and PLL errors of the two-ray model.
        const double h_ant = ant_enu.z();
        const double delta = refl ? refl->excess_m : 2.0 * h_ant * sin_el;
        const double alpha = o.multipath_amplitude;
        const double phase = 2.0 * kPi * delta / lambda + kPi;  // reflection flips the carrier phase
        excess_m = delta;
        code_error_m = MultipathCodeError_m(alpha, delta, phase, plan.chip_m, o.correlator_spacing_chips);
        phase_error_m = lambda / (2.0 * kPi) * std::atan2(alpha * std::sin(phase), 1.0 + alpha * std::cos(phase));
        cn0 += 20.0 * std::log10(std::hypot(1.0 + alpha * std::cos(phase), alpha * std::sin(phase)));
        state = "los_multipath";
      }
      if (refl) {
        reflector = std::string(ObjectKindName(snap.boxes[refl->box].kind)) + "_" +
                    std::to_string(snap.boxes[refl->box].id) + "_face" + std::to_string(refl->face);
      }
      if (const auto f = fade_dbhz.find(sat); f != fade_dbhz.end()) cn0 += f->second;
      cn0 += noise_rng.Normal(o.cn0_noise_dbhz);
      if (cn0 < o.tracking_threshold_dbhz) {
        ++report.absent;
        std::fprintf(signals_csv.value()->get(), "%d,%.3f,%s,%.3f,%.3f,absent_weak,%s,%s,%.3f,,%.2f,,%s\n", tag.week(),
                     tag.tow_s(), sat.ToString().c_str(), azel.azimuth_rad * kRadToDeg,
                     azel.elevation_rad * kRadToDeg, blocker, reflector.c_str(), excess_m, cn0,
                     blocked ? std::to_string(blocker_id).c_str() : "");
        continue;
      }

      // Pseudorange: the inverse of core/measurement.h's model plus the errors.
      const double klobuchar_m = (kFreqL1_hz / plan.frequency_hz) * (kFreqL1_hz / plan.frequency_hz) *
                                 KlobucharGpsDelayL1(nav.gps_iono, tag, llh, azel);
      const double iono_m = iono_scale * klobuchar_m;
      const double tropo_m = SaastamoinenDelay(llh, azel.elevation_rad, true_weather);
      const double isb_m = sat.system() == GnssSystem::kBeidou
                               ? o.beidou_isb_m
                               : (sat.system() == GnssSystem::kGalileo ? o.galileo_isb_m : 0.0);
      const double code_sigma = o.code_sigma_45_m * std::pow(10.0, (45.0 - cn0) / 20.0);
      const double code_noise = noise_rng.Normal(code_sigma);
      const double common = g.range_m + kSpeedOfLight_mps * (clock_bias_s - g.clock_s) + tropo_m + sc.sisre_m + isb_m;
      SatObservation obs;
      obs.sat = sat;
      obs.code = std::string("C") + plan.code;
      obs.band = plan.band;
      obs.pseudorange_m = common + kSpeedOfLight_mps * GroupDelay_s(*eph) + iono_m + code_error_m + code_noise;
      obs.carrier_cycles =
          (common - iono_m + phase_error_m + noise_rng.Normal(o.phase_sigma_m)) / lambda + sc.ambiguity_cycles;
      // Doppler (the carrier's rate): geometric range with the motion of the
      // rig and the satellite, troposphere minus ionosphere (both change
      // with the elevation), all numerically over +-50 ms; plus the rate of
      // the excess path and of both clocks.
      const auto carrier_range = [&](double dt_s, const Eigen::Vector3d& rx_t) {
        const Geometry gt = LightTime(*eph, t_true + dt_s, rx_t);
        const Llh llh_t = EcefToLlh(rx_t);
        const AzEl azel_t = AzElFromEnu(RotationEnuFromEcef(llh_t) * (gt.sat_rx_frame_m - rx_t));
        const double iono_t = iono_scale * (kFreqL1_hz / plan.frequency_hz) * (kFreqL1_hz / plan.frequency_hz) *
                              KlobucharGpsDelayL1(nav.gps_iono, tag + dt_s, llh_t, azel_t);
        return gt.range_m + SaastamoinenDelay(llh_t, azel_t.elevation_rad, true_weather) - iono_t;
      };
      const double range_rate =
          (carrier_range(kDopplerStep_s, rx_p) - carrier_range(-kDopplerStep_s, rx_m)) / (2.0 * kDopplerStep_s);
      const double rate_mps = range_rate + excess_rate_mps +
                              kSpeedOfLight_mps * (clock_drift_sps - g.clock_drift_sps) +
                              noise_rng.Normal(o.doppler_sigma_mps);
      obs.doppler_hz = -rate_mps / lambda;
      obs.cn0_dbhz = std::round(cn0 * 4.0) / 4.0;
      if (o.second_frequency) {
        // The second code: the same geometry, clocks, troposphere and
        // reflection; the ionosphere scaled by (f1/f2)^2, its own group
        // delay, multipath of its own wavelength and chip, its own noise.
        const SecondPlan p2 = SecondPlanOf(sat.system());
        const double cn0_2 = cn0 + p2.cn0_offset_db + second_rng.Normal(o.cn0_noise_dbhz);
        if (cn0_2 >= o.tracking_threshold_dbhz) {
          double code_error2_m = code_error_m;
          if (!blocked && std::strcmp(state, "los_multipath") == 0) {
            const double lambda2 = kSpeedOfLight_mps / p2.frequency_hz;
            const double phase2 = 2.0 * kPi * excess_m / lambda2 + kPi;
            code_error2_m = MultipathCodeError_m(o.multipath_amplitude, excess_m, phase2, p2.chip_m,
                                                 o.correlator_spacing_chips);
          }
          const double ratio = plan.frequency_hz / p2.frequency_hz;
          const double sigma2 = o.code_sigma_45_m * std::pow(10.0, (45.0 - cn0_2) / 20.0);
          obs.code2 = std::string("C") + p2.code;
          obs.band2 = p2.band;
          obs.pseudorange2_m = common + kSpeedOfLight_mps * SecondGroupDelay_s(*eph) + ratio * ratio * iono_m +
                               code_error2_m + second_rng.Normal(sigma2);
          obs.cn0_2_dbhz = std::round(cn0_2 * 4.0) / 4.0;
        }
      }
      epoch.sats.push_back(obs);
      ++report.satellite_epochs;
      if (!blocked) {
        ++report.los;
        if (std::strcmp(state, "los_multipath") == 0) ++report.multipath;
      } else if (by_bus) {
        ++report.nlos_bus;
        bus_excess_sum += excess_m;
      } else if (by_building) {
        ++report.nlos_building;
      } else {
        ++report.nlos_vehicle;
      }
      if (blocked) report.max_nlos_excess_m = std::max(report.max_nlos_excess_m, excess_m);
      if (by_bus) std::fprintf(blocked_csv.value()->get(), "%d,%.3f,%s\n", tag.week(), tag.tow_s(), sat.ToString().c_str());
      std::fprintf(signals_csv.value()->get(), "%d,%.3f,%s,%.3f,%.3f,%s,%s,%s,%.3f,%.3f,%.2f,%.3f,%s\n", tag.week(),
                   tag.tow_s(), sat.ToString().c_str(), azel.azimuth_rad * kRadToDeg, azel.elevation_rad * kRadToDeg,
                   state, blocker, reflector.c_str(), excess_m, code_error_m, obs.cn0_dbhz,
                   code_error_m + code_noise + sc.sisre_m + (iono_m - klobuchar_m) +
                       (tropo_m - SaastamoinenDelay(llh, azel.elevation_rad)),
                   blocked ? std::to_string(blocker_id).c_str() : "");
    }
    obs_writer.value()->Write(epoch);
    ++report.epochs;
    const Llh truth_llh = EcefToLlh(rx);
    std::fprintf(truth_csv.value()->get(), "%d,%.6f,%.10f,%.10f,%.4f\n", t_true.week(), t_true.tow_s(),
                 truth_llh.lat_rad * kRadToDeg, truth_llh.lon_rad * kRadToDeg, truth_llh.height_m);
    std::fprintf(pose_csv.value()->get(), "%d,%.3f,0.000,0.000,%.4f\n", tag.week(), tag.tow_s(),
                 rig.heading_rad * kRadToDeg);
    // Receiver clock: bias integrates the drift, the drift is a random walk.
    clock_bias_s += clock_drift_sps * dt;
    clock_drift_sps += clock_rng.Normal(o.clock_drift_noise_sps * std::sqrt(dt));
  }
  epoch_bar.Update(num_epochs, num_epochs);
  epoch_bar.Finish();

  // LiDAR scans (GPST times, the middle of each turn), every keep_every-th
  // written, and the truth of the vehicles in each (sim/objects.csv).
  if (o.lidar) {
    const LidarOptions lo = LidarOptionsOf(o);
    LidarScanner scanner(scene, lo);
    auto objects_csv = OpenCsv(out_dir + "/sim/objects.csv",
                               "scan_file,gps_week,gps_tow_s,object_id,kind,cx_m,cy_m,cz_m,yaw_rad,length_m,width_m,"
                               "height_m,visible_points,distance_m,moving,occluded_fraction,end_on,visible_length_m,"
                               "visible_top_m");
    if (!objects_csv.ok()) return objects_csv.status();
    const bool with_time = o.lidar_distortion && o.lidar_time_field;
    perception::Scan scan;
    const int num_scans = static_cast<int>(std::floor(o.duration_s * o.lidar_rate_hz + 1e-9));
    ProgressBar scan_bar("scans", "scans", progress);
    for (int j = 0; j < num_scans; j += o.lidar_keep_every) {
      scan_bar.Update(j / o.lidar_keep_every, (num_scans + o.lidar_keep_every - 1) / o.lidar_keep_every);
      const double t_rel = j / o.lidar_rate_hz;
      const GpsTime t = start + t_rel;
      const LidarReturns& returns = scanner.Scan(t_rel);
      const std::string file = Fmt("%06d.pcd", j);
      NoisyScan(returns, lo.noise_m, with_time, &lidar_rng, &scan);
      st = perception::WritePcdBinary(out_dir + "/lidar/" + file, scan);
      if (!st.ok()) return st;
      std::fprintf(index_csv->get(), "%d,%.3f,%s\n", t.week(), t.tow_s(), file.c_str());
      const RigState rig = scene.Rig(t_rel);
      for (const ObjectTruth& v : VehiclesInScan(scene, rig, returns, t_rel, o.lidar_max_range_m)) {
        std::fprintf(objects_csv.value()->get(), "%s,%d,%.3f,%d,%s,%.3f,%.3f,%.3f,%.5f,%.2f,%.2f,%.2f,%d,%.3f,%d,%.4f,%d,%s,%s\n",
                     file.c_str(), t.week(), t.tow_s(), v.id, VehicleTypeName(v.type), v.center_lidar_m.x(),
                     v.center_lidar_m.y(), v.center_lidar_m.z(), v.yaw_lidar_rad, v.size_m.x(), v.size_m.y(),
                     v.size_m.z(), v.visible_points, v.distance_m, v.moving ? 1 : 0, v.occluded_fraction,
                     v.end_on ? 1 : 0, OptionalMetres(v.visible_length_m).c_str(),
                     OptionalMetres(v.visible_top_m).c_str());
      }
      ++report.scans;
    }
    scan_bar.Update(report.scans, report.scans);
    scan_bar.Finish();
    st = index_csv->Close();
    if (!st.ok()) return st;
    st = objects_csv.value()->Close();
    if (!st.ok()) return st;
  }
  for (auto* r : {&truth_csv, &pose_csv, &blocked_csv, &signals_csv}) {
    st = r->value()->Close();
    if (!st.ok()) return st;
  }
  st = obs_writer.value()->Close();
  if (!st.ok()) return st;
  report.mean_nlos_bus_excess_m = report.nlos_bus > 0 ? bus_excess_sum / report.nlos_bus : 0.0;
  report.time_s = std::chrono::duration<double>(Clock::now() - t_start).count();
  return report;
}

}  // namespace skygraph::sim
