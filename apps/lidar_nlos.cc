#include "apps/lidar_nlos.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include <Eigen/Dense>

#include "core/constants.h"
#include "core/file_util.h"
#include "core/geodesy.h"
#include "core/line_reader.h"
#include "perception/scan_io.h"

namespace skygraph {
namespace {

std::string Trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r");
  const size_t e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

bool ToDouble(const std::string& s, double* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return *end == '\0' && std::isfinite(*v);
}

std::string Dirname(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

double WrapPi(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a <= -kPi) a += 2 * kPi;
  return a;
}

}  // namespace

std::string LidarNlosOptions::Validate() const {
  perception::NlosMethod m;
  if (!perception::ParseNlosMethod(method, &m)) return "lidar nlos: unknown method '" + method + "' (paper, geometric)";
  if (!(match_tolerance_s > 0.0)) return "lidar nlos: match_tolerance_s must be > 0";
  if (!(pose_max_gap_s >= 0.0)) return "lidar nlos: pose_max_gap_s must be >= 0";
  if (antenna_in_lidar_m && !antenna_in_lidar_m->allFinite()) return "lidar nlos: antenna_in_lidar_m must be finite";
  if (static_heading_deg && !std::isfinite(*static_heading_deg)) return "lidar nlos: static_heading_deg must be finite";
  if (!(course_min_speed_mps > 0.0)) return "lidar nlos: course_min_speed_mps must be > 0";
  if (!(look_face_margin_m > 0.0)) return "lidar nlos: look_face_margin_m must be > 0";
  if (!(look_through_inset_m >= 0.0)) return "lidar nlos: look_through_inset_m must be >= 0";
  if (!(track_lag_s >= 0.0 && track_lag_s <= 60.0)) return "lidar nlos: track_lag_s must be in [0, 60] seconds";
  if (track_lag_min_detections < 1) return "lidar nlos: track_lag_min_detections must be >= 1";
  if (const std::string v = consistency.Validate(); !v.empty()) return "lidar nlos: consistency: " + v;
  for (const std::string& v : {detector.Validate(), tracker.Validate(), los.Validate()}) {
    if (!v.empty()) return v;
  }
  return "";
}

Result<std::vector<LidarScanEntry>> ReadLidarIndex(const std::string& path) {
  auto reader = LineReader::Open(path);
  if (!reader.ok()) return reader.status();
  LineReader& in = *reader.value();
  const std::string dir = Dirname(path);
  std::vector<LidarScanEntry> out;
  std::string line;
  while (in.Next(&line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> f = SplitFields(line, ',');
    double week = 0, tow = 0;
    if (f.size() != 3 || !ToDouble(f[0], &week) || !ToDouble(f[1], &tow) || f[2].empty()) {
      if (in.line_number() == 1 && !f.empty() && f[0] == "gps_week") continue;  // header
      return Result<std::vector<LidarScanEntry>>::Error(in.Where("expected gps_week,gps_tow_s,file"));
    }
    LidarScanEntry e;
    if (!GpsTimeFromWeekTow(week, tow, &e.time)) {
      return Result<std::vector<LidarScanEntry>>::Error(in.Where(
          "expected a whole GPS week 0-" + std::to_string(kMaxGpsWeek) + " and seconds of week 0-604800"));
    }
    e.path = f[2][0] == '/' ? f[2] : dir + "/" + f[2];
    e.line = in.line_number();
    if (!out.empty() && e.time < out.back().time) {
      return Result<std::vector<LidarScanEntry>>::Error(in.Where("rows are not in time order"));
    }
    out.push_back(e);
  }
  if (!in.error().empty()) return Result<std::vector<LidarScanEntry>>::Error(in.error());
  if (out.empty()) return Result<std::vector<LidarScanEntry>>::Error(path + ": no scan listed");
  return out;
}

Result<RigFlags> ReadRigFlags(const std::string& path) {
  auto reader = LineReader::Open(path);
  if (!reader.ok()) return reader.status();
  LineReader& in = *reader.value();
  RigFlags rig;
  perception::LidarTurn turn;  // kept only when --lidar_rate_hz is given
  bool has_rate = false;
  std::string line;
  while (in.Next(&line)) {
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line = line.substr(0, hash);
    line = Trim(line);
    if (line.empty()) continue;
    if (line.rfind("--", 0) != 0 || line.find('=') == std::string::npos) {
      return Result<RigFlags>::Error(in.Where("expected --name=value"));
    }
    const std::string name = line.substr(2, line.find('=') - 2), value = line.substr(line.find('=') + 1);
    if (name == "antenna_in_lidar_m") {
      const std::vector<std::string> f = SplitFields(value, ',');
      Eigen::Vector3d a;
      if (f.size() != 3 || !ToDouble(f[0], &a.x()) || !ToDouble(f[1], &a.y()) || !ToDouble(f[2], &a.z())) {
        return Result<RigFlags>::Error(in.Where("--antenna_in_lidar_m expects x,y,z in metres"));
      }
      rig.antenna_in_lidar_m = a;
    } else if (name == "static_heading_deg") {
      double h = 0;
      if (!ToDouble(value, &h)) return Result<RigFlags>::Error(in.Where("--static_heading_deg expects degrees"));
      rig.static_heading_deg = h;
    } else if (name == "lidar_model") {
      rig.lidar_model = value;
    } else if (name == "ego_box_m") {
      const std::vector<std::string> f = SplitFields(value, ',');
      perception::AxisBox box;
      bool ok = f.size() == 6;
      for (size_t i = 0; ok && i < 6; ++i) {
        double v = 0;
        ok = ToDouble(f[i], &v);
        (i < 3 ? box.min_m : box.max_m)[static_cast<int>(i % 3)] = static_cast<float>(v);
      }
      if (!ok || !(box.min_m.array() <= box.max_m.array()).all()) {
        return Result<RigFlags>::Error(in.Where("--ego_box_m expects xmin,ymin,zmin,xmax,ymax,zmax in metres, min <= max"));
      }
      rig.ego_box_m = box;
    } else if (name == "lidar_height_m") {
      double h = 0;
      if (!ToDouble(value, &h)) return Result<RigFlags>::Error(in.Where("--lidar_height_m expects metres"));
      rig.lidar_height_m = h;
    } else if (name == "lidar_rate_hz") {
      double r = 0;
      if (!ToDouble(value, &r) || !(r > 0.0 && r <= 100.0)) {
        return Result<RigFlags>::Error(in.Where("--lidar_rate_hz expects turns per second in (0, 100]"));
      }
      turn.rate_hz = r;
      has_rate = true;
    } else if (name == "lidar_rotation") {
      if (value != "ccw" && value != "cw") return Result<RigFlags>::Error(in.Where("--lidar_rotation expects ccw or cw"));
      turn.ccw = value == "ccw";
    } else if (name == "lidar_scan_start_azimuth_deg") {
      double a = 0;
      if (!ToDouble(value, &a)) return Result<RigFlags>::Error(in.Where("--lidar_scan_start_azimuth_deg expects degrees"));
      turn.start_azimuth_rad = a * kDegToRad;
    }
  }
  if (!in.error().empty()) return Result<RigFlags>::Error(in.error());
  if (has_rate) rig.lidar_turn = turn;
  return rig;
}

Result<std::vector<PoseRow>> ReadPoseCsv(const std::string& path) {
  auto reader = LineReader::Open(path);
  if (!reader.ok()) return reader.status();
  LineReader& in = *reader.value();
  std::vector<PoseRow> out;
  std::string line;
  while (in.Next(&line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> f = SplitFields(line, ',');
    double v[5];
    bool ok = f.size() == 5;
    for (size_t i = 0; ok && i < 5; ++i) ok = ToDouble(f[i], &v[i]);
    if (!ok) {
      if (in.line_number() == 1 && !f.empty() && f[0] == "gps_week") continue;
      return Result<std::vector<PoseRow>>::Error(in.Where("expected gps_week,gps_tow_s,roll_deg,pitch_deg,heading_deg"));
    }
    PoseRow p;
    if (!GpsTimeFromWeekTow(v[0], v[1], &p.time)) {
      return Result<std::vector<PoseRow>>::Error(in.Where("expected a whole GPS week 0-" + std::to_string(kMaxGpsWeek) +
                                                          " and seconds of week 0-604800"));
    }
    p.attitude.roll_rad = v[2] * kDegToRad;
    p.attitude.pitch_rad = v[3] * kDegToRad;
    p.attitude.heading_rad = v[4] * kDegToRad;
    if (!out.empty() && p.time < out.back().time) {
      return Result<std::vector<PoseRow>>::Error(in.Where("rows are not in time order"));
    }
    out.push_back(p);
  }
  if (!in.error().empty()) return Result<std::vector<PoseRow>>::Error(in.error());
  return out;
}

std::optional<Eigen::Vector3d> DopplerVelocity(const MeasurementSet& set, const Eigen::Vector3d& position_ecef_m) {
  // Range rate -lambda D = e . (v_sat - v_rx) + c (drift_rx - drift_sat), e towards the satellite:
  // e . v_rx - b = e . v_sat - c drift_sat + lambda D, unknowns (v_rx, b = c drift_rx).
  struct Row {
    Eigen::Vector4d a;
    double y;
  };
  std::vector<Row> rows;
  for (const Measurement& m : set.meas) {
    if (!m.Modelled() || !(m.range_m > 0.0) || !HasValue(m.doppler_hz) || !(m.frequency_hz > 0.0)) continue;
    if (m.azel.elevation_rad < 10.0 * kDegToRad) continue;
    const Eigen::Vector3d e = (m.sat_pos_rx_frame_m - position_ecef_m).normalized();
    const double lambda = kSpeedOfLight_mps / m.frequency_hz;
    Row r;
    r.a << e, -1.0;
    r.y = e.dot(m.sat_vel_rx_frame_mps) - kSpeedOfLight_mps * m.sat_state.clock_drift_sps + lambda * m.doppler_hz;
    rows.push_back(r);
  }
  constexpr double kMaxResidual_mps = 1.0;
  while (rows.size() >= 5) {
    Eigen::Matrix4d N = Eigen::Matrix4d::Zero();
    Eigen::Vector4d b = Eigen::Vector4d::Zero();
    for (const Row& r : rows) {
      N += r.a * r.a.transpose();
      b += r.a * r.y;
    }
    const Eigen::Vector4d x = N.ldlt().solve(b);
    if (!x.allFinite()) return std::nullopt;
    size_t worst = 0;
    double worst_res = -1.0;
    for (size_t i = 0; i < rows.size(); ++i) {
      const double res = std::abs(rows[i].a.dot(x) - rows[i].y);
      if (res > worst_res) {
        worst_res = res;
        worst = i;
      }
    }
    if (worst_res <= kMaxResidual_mps) return Eigen::Vector3d(x.head<3>());
    rows.erase(rows.begin() + static_cast<long>(worst));
  }
  return std::nullopt;
}

RigMotion MotionFromSet(const MeasurementSet& set, const Eigen::Vector3d& position_ecef_m) {
  RigMotion m;
  m.position_ecef_m = position_ecef_m;
  m.velocity_ecef_mps = DopplerVelocity(set, position_ecef_m);
  return m;
}

LidarNlosMarker::LidarNlosMarker(const LidarNlosOptions& options, const perception::DetectorOptions& detector)
    : options_(options), detector_(detector), classifier_([&] {
        perception::LosOptions los = options.los;
        perception::ParseNlosMethod(options.method, &los.method);
        return los;
      }()),
      cn0_profile_(options.los.possible.band_deg),
      tracker_(options.tracker) {}

Result<std::unique_ptr<LidarNlosMarker>> LidarNlosMarker::Open(const LogPaths& log, const LidarNlosOptions& options) {
  using R = Result<std::unique_ptr<LidarNlosMarker>>;
  const std::string invalid = options.Validate();
  if (!invalid.empty()) return R::Error(invalid);
  if (log.lidar_index.empty()) return R::Error(log.dir + "/lidar/index.csv: missing (LiDAR NLOS marks need the log's lidar/)");
  auto scans = ReadLidarIndex(log.lidar_index);
  if (!scans.ok()) return scans.status();
  RigFlags rig;
  if (!log.rig_flags.empty()) {
    auto r = ReadRigFlags(log.rig_flags);
    if (!r.ok()) return r.status();
    rig = r.value();
  }
  if (options.antenna_in_lidar_m) rig.antenna_in_lidar_m = options.antenna_in_lidar_m;
  if (options.static_heading_deg) rig.static_heading_deg = options.static_heading_deg;
  if (!rig.antenna_in_lidar_m) {
    return R::Error((log.rig_flags.empty() ? log.dir + "/rig.flags: missing" : log.rig_flags + ": no --antenna_in_lidar_m") +
                    " (the antenna position in the LiDAR frame is needed)");
  }
  // The rig decides what is ego and which sensor it is, unless the user says otherwise.
  perception::DetectorOptions detector = options.detector;
  std::vector<std::string> warnings;
  if (detector.lidar_model.empty() && !rig.lidar_model.empty()) {
    if (perception::FindSensorModel(rig.lidar_model) != nullptr) {
      detector.lidar_model = rig.lidar_model;
    } else {
      warnings.push_back(log.rig_flags + ": --lidar_model=" + rig.lidar_model + " is not one of " +
                         perception::SensorModelNames() + ": the HDL-32E's beams and blind radius are assumed");
    }
  }
  if (!detector.crop.ego_box && rig.ego_box_m) detector.crop.ego_box = rig.ego_box_m;
  if (!detector.ground.expected_z0_m && rig.lidar_height_m) detector.ground.expected_z0_m = -*rig.lidar_height_m;
  std::unique_ptr<LidarNlosMarker> m(new LidarNlosMarker(options, detector));
  m->warnings_ = std::move(warnings);
  m->scans_ = std::move(scans.value());
  m->index_path_ = log.lidar_index;
  m->antenna_in_lidar_m_ = *rig.antenna_in_lidar_m;
  if (rig.static_heading_deg) m->static_heading_rad_ = *rig.static_heading_deg * kDegToRad;
  m->turn_ = rig.lidar_turn;
  if (!log.pose.empty()) {
    auto p = ReadPoseCsv(log.pose);
    if (!p.ok()) return p.status();
    m->poses_ = std::move(p.value());
  }
  // The scan period (median spacing of the index): a track survives at least one missed scan.
  if (m->scans_.size() >= 2) {
    std::vector<double> dt;
    for (size_t i = 1; i < m->scans_.size(); ++i) dt.push_back(m->scans_[i].time - m->scans_[i - 1].time);
    std::nth_element(dt.begin(), dt.begin() + static_cast<long>(dt.size() / 2), dt.end());
    m->scan_period_s_ = std::max(1e-3, dt[dt.size() / 2]);
  }
  perception::TrackerOptions tracker = options.tracker;
  tracker.max_unseen_s = std::max(tracker.max_unseen_s, 1.5 * m->scan_period_s_);
  tracker.max_hidden_s = std::max(tracker.max_hidden_s, tracker.max_unseen_s);
  m->tracker_ = perception::BusTracker(tracker);
  return m;
}

int LidarNlosMarker::MatchScan(GpsTime t) const {
  const auto it = std::lower_bound(scans_.begin(), scans_.end(), t,
                                   [](const LidarScanEntry& e, GpsTime x) { return e.time < x; });
  int best = -1;
  double best_dt = options_.match_tolerance_s + 1e-9;
  for (auto c : {it, it == scans_.begin() ? it : it - 1}) {
    if (c == scans_.end()) continue;
    const double dt = std::abs(c->time - t);
    if (dt <= best_dt) {
      best_dt = dt;
      best = static_cast<int>(c - scans_.begin());
    }
  }
  return best;
}

Result<perception::RigAttitude> LidarNlosMarker::AttitudeAt(GpsTime t, std::string* source) const {
  if (!poses_.empty()) {
    const auto it = std::lower_bound(poses_.begin(), poses_.end(), t, [](const PoseRow& p, GpsTime x) { return p.time < x; });
    if (it != poses_.end() && it != poses_.begin()) {
      const PoseRow &a = *(it - 1), &b = *it;
      const double span = b.time - a.time;
      if (span <= options_.pose_max_gap_s) {
        const double w = span > 0 ? (t - a.time) / span : 0.0;
        perception::RigAttitude r;
        r.roll_rad = a.attitude.roll_rad + w * (b.attitude.roll_rad - a.attitude.roll_rad);
        r.pitch_rad = a.attitude.pitch_rad + w * (b.attitude.pitch_rad - a.attitude.pitch_rad);
        r.heading_rad = a.attitude.heading_rad + w * WrapPi(b.attitude.heading_rad - a.attitude.heading_rad);
        if (source != nullptr) *source = "pose.csv";
        return r;
      }
    }
    // Outside the table or across a gap: the nearest row within the gap bound.
    const PoseRow* nearest = nullptr;
    for (auto c : {it, it == poses_.begin() ? it : it - 1}) {
      if (c == poses_.end()) continue;
      if (std::abs(c->time - t) <= options_.pose_max_gap_s && (nearest == nullptr || std::abs(c->time - t) < std::abs(nearest->time - t))) {
        nearest = &*c;
      }
    }
    if (nearest != nullptr) {
      if (source != nullptr) *source = "pose.csv";
      return nearest->attitude;
    }
  }
  const MotionSample* sample = SampleFor(t);
  if (sample != nullptr && sample->course_rad) {
    // The course of the velocity (turning at its last rate while moving), held while stopped.
    perception::RigAttitude r;
    r.heading_rad = *sample->course_rad + (sample->moving ? sample->course_rate_radps * (t - sample->time) : 0.0);
    if (source != nullptr) *source = sample->moving ? "course" : "held course";
    return r;
  }
  if (static_heading_rad_) {
    perception::RigAttitude r;
    r.heading_rad = *static_heading_rad_;
    if (source != nullptr) *source = "static";
    return r;
  }
  return Result<perception::RigAttitude>::Error("pose.csv has no attitude within " + std::to_string(options_.pose_max_gap_s) +
                                                " s of " + t.ToString() + ", the rig has not moved yet (no course) and " +
                                                "rig.flags has no --static_heading_deg");
}

// The C/N0 of every satellite with current geometry into the profile, once per epoch.
void LidarNlosMarker::Profile(const MeasurementSet& set) {
  if (profiled_until_ && !(set.time > *profiled_until_)) return;
  profiled_until_ = set.time;
  for (const Measurement& m : set.meas) {
    if (m.Modelled() && m.range_m > 0.0) cn0_profile_.Add(m.azel.elevation_rad, m.cn0_dbhz);
  }
}

void LidarNlosMarker::Observe(GpsTime t, const RigMotion& motion, const MeasurementSet* set) {
  if (set != nullptr) Profile(*set);
  if (motion.position_ecef_m && !origin_ecef_m_) {
    origin_ecef_m_ = *motion.position_ecef_m;
    R_enu_ecef_ = RotationEnuFromEcef(EcefToLlh(*motion.position_ecef_m));
  }
  MotionSample s;
  s.time = t;
  s.velocity_enu_mps = motion.velocity_ecef_mps && origin_ecef_m_ ? Eigen::Vector3d(R_enu_ecef_ * *motion.velocity_ecef_mps)
                                                                  : Eigen::Vector3d::Zero();
  const MotionSample* prev = motion_.empty() ? nullptr : &motion_.back();
  const double dt = prev != nullptr ? t - prev->time : 0.0;
  if (prev != nullptr) {
    s.world_m = prev->world_m;
    s.course_rad = prev->course_rad;
    // Dead reckoning: smooth where the epochs' positions are not (metres of NLOS error).
    if (dt > 0.0 && dt <= 10.0) s.world_m += 0.5 * (prev->velocity_enu_mps + s.velocity_enu_mps) * dt;
  }
  const Eigen::Vector3d& v = s.velocity_enu_mps;
  if (v.head<2>().norm() >= options_.course_min_speed_mps) {
    const double course = std::atan2(v.x(), v.y());  // clockwise from north
    s.course_rate_radps = prev != nullptr && prev->moving && prev->course_rad && dt > 0.0 ? WrapPi(course - *prev->course_rad) / dt : 0.0;
    s.course_rad = course;
    s.moving = true;
  }
  if (prev != nullptr && t < prev->time) motion_.clear();  // out of order: start again (the callers' epochs are in order)
  motion_.push_back(s);
  // Kept as far back as a scan can still be tracked or marked from (a day-long log holds what a minute does).
  const perception::TrackerOptions& to = tracker_.options();
  const double keep_s = options_.track_lag_s + to.LongestLife_s() + 10.0;
  size_t old = 0;
  while (old + 1 < motion_.size() && motion_[old].time < t - keep_s) ++old;
  if (old > 0) motion_.erase(motion_.begin(), motion_.begin() + static_cast<long>(old));
}

const LidarNlosMarker::MotionSample* LidarNlosMarker::SampleFor(GpsTime t) const {
  if (motion_.empty()) return nullptr;
  const auto it = std::lower_bound(motion_.begin(), motion_.end(), t,
                                   [](const MotionSample& m, GpsTime x) { return m.time < x; });
  return it == motion_.end() ? &motion_.back() : &*it;
}

Eigen::Vector3d LidarNlosMarker::WorldAntennaAt(GpsTime t) const {
  const MotionSample* s = SampleFor(t);
  return s != nullptr ? Eigen::Vector3d(s->world_m + s->velocity_enu_mps * (t - s->time)) : Eigen::Vector3d::Zero();
}

perception::ScanMotion LidarNlosMarker::MotionAt(GpsTime t, const perception::RigAttitude& attitude) const {
  perception::ScanMotion m;
  const MotionSample* sample = SampleFor(t);
  if (sample == nullptr) return m;
  m.velocity_mps = perception::RotationEnuFromLidar(attitude).transpose() * sample->velocity_enu_mps;
  // Body rates: from pose.csv around t, else the turning of the course.
  constexpr double kHalfStep_s = 0.05;
  auto before = AttitudeAt(t - kHalfStep_s), after = AttitudeAt(t + kHalfStep_s);
  if (!poses_.empty() && before.ok() && after.ok()) {
    const double k = 1.0 / (2.0 * kHalfStep_s);
    m.angular_rate_radps = Eigen::Vector3d((after->roll_rad - before->roll_rad) * k,
                                           -(after->pitch_rad - before->pitch_rad) * k,
                                           -WrapPi(after->heading_rad - before->heading_rad) * k);
  } else if (sample->moving) {
    m.angular_rate_radps = Eigen::Vector3d(0.0, 0.0, -sample->course_rate_radps);
  }
  return m;
}

Result<const perception::DetectionResult*> LidarNlosMarker::Detect(size_t scan_index, bool with_motion) {
  using R = Result<const perception::DetectionResult*>;
  if (scan_index >= scans_.size()) return R::Error("scan index out of range");
  auto it = cache_.find(scan_index);
  if (it != cache_.end()) return &it->second;
  auto read = ReadScanAt(scan_index);
  if (!read.ok()) return read.status();
  const perception::Scan& scan = *read.value();
  // Deskew a raw scan: per-point times from its `time` field, else from the rig's turn.
  std::vector<float> times;
  if (options_.deskew && with_motion) {
    if (!scan.time_s.empty()) times = scan.time_s;
    else if (turn_) perception::PointTimesFromAzimuth(scan.points, *turn_, &times);
  }
  perception::ScanMotion motion;
  if (!times.empty()) {
    auto att = AttitudeAt(scans_[scan_index].time);
    if (att.ok()) motion = MotionAt(scans_[scan_index].time, att.value());
  }
  perception::DetectionResult result;
  perception::Points& points = points_[scan_index];
  if (!times.empty() && !motion.IsZero()) {
    perception::Deskew(scan.points, times, motion, 0.0, &points);
    result = detector_.Detect(points, scan.points, scan.ring, times);
  } else {
    points = scan.points;
    result = detector_.Detect(scan.points, scan.points, scan.ring);
  }
  // Points are kept for the scans the tracking passes around this one can still use.
  const double keep_s = tracker_.options().max_hidden_s + (options_.track ? options_.track_lag_s : 0.0) + 1.0;
  const GpsTime keep_from = scans_[scan_index].time - keep_s;
  while (!points_.empty() && scans_[points_.begin()->first].time < keep_from) points_.erase(points_.begin());
  return &cache_.emplace(scan_index, std::move(result)).first->second;
}

Result<const perception::Scan*> LidarNlosMarker::ReadScanAt(size_t scan_index) {
  using R = Result<const perception::Scan*>;
  if (scan_index >= scans_.size()) return R::Error("scan index out of range");
  if (slot_index_ != scan_index) {
    slot_index_ = static_cast<size_t>(-1);
    auto read = perception::ReadScan(scans_[scan_index].path);
    if (!read.ok()) return read.status();
    slot_ = std::move(read.value());
    slot_index_ = scan_index;
    points_dropped_[scan_index] = slot_.nonfinite_dropped;
  }
  return &slot_;
}

size_t LidarNlosMarker::points_dropped(size_t scan_index) const {
  auto it = points_dropped_.find(scan_index);
  return it == points_dropped_.end() ? 0 : it->second;
}

Result<const perception::DetectionResult*> LidarNlosMarker::Detections(size_t scan_index) {
  return Detect(scan_index, false);
}

const perception::Points* LidarNlosMarker::ScanPoints(size_t scan_index) {
  auto it = points_.find(scan_index);
  if (it != points_.end()) return &it->second;
  // Detected before and dropped from the cache: read its points again (not deskewed).
  auto scan = ReadScanAt(scan_index);
  if (!scan.ok()) return nullptr;
  return &(points_[scan_index] = scan.value()->points);
}

bool LidarNlosMarker::UpdateTrackerWithScan(size_t i, double t_tracker, double time_sign, perception::BusTracker* tracker) {
  const GpsTime ts = scans_[i].time;
  auto att = AttitudeAt(ts);
  if (!att.ok()) return false;  // no heading yet: the epoch is not marked either (counted in Mark)
  auto det = Detect(i, true);
  if (!det.ok()) return false;  // unreadable: no track update (counted by LidarMarks when an epoch needs it)
  const perception::Points* points = ScanPoints(i);
  if (points == nullptr) return false;
  const Eigen::Matrix3d R_enu_lidar = perception::RotationEnuFromLidar(att.value());
  const Eigen::Vector3d world = WorldAntennaAt(ts);
  std::vector<perception::BusMeasurement> buses;
  for (const perception::Detection& d : det.value()->detections) {
    if (!d.bus && !(d.possible && tracker->options().possible_updates)) continue;
    perception::BusMeasurement b;
    b.possible = !d.bus;
    b.box = perception::BoxToEnu(d.extended, antenna_in_lidar_m_, R_enu_lidar);
    b.box.center_m += world;
    b.extension_m = std::max(d.extended.length_m - d.box.length_m, d.extended.width_m - d.box.width_m);
    b.time_offset_s = time_sign * d.time_s;
    buses.push_back(b);
  }
  // A predicted bus, back in the scan's frame: what do its rays show?
  const auto look = [&](const perception::Box3& world_box) {
    perception::Box3 b = world_box;
    b.center_m = R_enu_lidar.transpose() * (world_box.center_m - world) + antenna_in_lidar_m_;
    b.axes = R_enu_lidar.transpose() * world_box.axes;
    return perception::LookInto(*points, b, options_.look_face_margin_m, detector_.options().crop.ego_box,
                                options_.look_through_inset_m);
  };
  tracker->Update(t_tracker, buses, look);
  return true;
}

Result<bool> LidarNlosMarker::TrackScans(GpsTime t) {
  const GpsTime t0 = scans_.front().time;
  while (next_track_scan_ < scans_.size() && scans_[next_track_scan_].time <= t + options_.match_tolerance_s) {
    const size_t i = next_track_scan_++;
    const GpsTime ts = scans_[i].time;
    if (ts < t - tracker_.options().LongestLife_s()) continue;  // older than any track could live
    UpdateTrackerWithScan(i, ts - t0, 1.0, &tracker_);
  }
  return true;
}

std::vector<perception::Box3> LidarNlosMarker::BackwardBoxes(GpsTime t, std::vector<int>* ids) {
  std::vector<perception::Box3> out;
  ids->clear();
  if (options_.track_lag_s <= 0.0 || motion_.empty() || !(motion_.back().time > t)) return out;
  // The scans after t whose motion is observed (at most the lag ahead), last first.
  const double tol = options_.match_tolerance_s;
  GpsTime horizon = t + options_.track_lag_s;
  if (motion_.back().time + tol < horizon) horizon = motion_.back().time + tol;
  const auto first = std::lower_bound(scans_.begin(), scans_.end(), t - tol,
                                      [](const LidarScanEntry& e, GpsTime x) { return e.time < x; });
  const auto last = std::upper_bound(scans_.begin(), scans_.end(), horizon,
                                     [](GpsTime x, const LidarScanEntry& e) { return x < e.time; });
  if (first >= last) return out;
  perception::BusTracker back(tracker_.options());
  for (auto it = last; it != first;) {
    --it;
    const size_t i = static_cast<size_t>(it - scans_.begin());
    UpdateTrackerWithScan(i, horizon - it->time, -1.0, &back);
  }
  std::vector<int> back_ids;
  const std::vector<perception::Box3> boxes = back.Predict(horizon - t, &back_ids);
  for (size_t k = 0; k < boxes.size(); ++k) {
    if (back.tracks()[k].hits < options_.track_lag_min_detections) continue;
    out.push_back(boxes[k]);
    ids->push_back(kBackwardTrackId + back_ids[k]);
  }
  return out;
}

Result<std::vector<perception::Box3>> LidarNlosMarker::ScanBoxesAt(size_t scan, GpsTime t,
                                                                   const perception::RigAttitude& fallback,
                                                                   bool possible) {
  auto det = Detect(scan, true);
  if (!det.ok()) return det.status();
  auto att_scan = AttitudeAt(scans_[scan].time);
  const Eigen::Matrix3d R_enu_lidar = perception::RotationEnuFromLidar(att_scan.ok() ? att_scan.value() : fallback);
  std::vector<perception::Box3> boxes;
  for (const perception::Detection& d : det.value()->detections) {
    if (possible ? !d.possible : !d.bus) continue;
    // Seen at the scan's time (plus its points' mean time): the rig moved by v * (t_epoch - t_seen) since.
    perception::Box3 b = perception::BoxToEnu(d.extended, antenna_in_lidar_m_, R_enu_lidar);
    b.center_m += WorldAntennaAt(scans_[scan].time + d.time_s) - WorldAntennaAt(t);
    boxes.push_back(b);
  }
  return boxes;
}

Result<bool> LidarNlosMarker::MarkObserved(MeasurementSet* set, std::vector<LosMark>* marks_out) {
  last_ = LidarEpochReport();
  last_.time = set->time;
  const int scan = MatchScan(set->time);
  auto att = AttitudeAt(set->time);
  if (options_.track && att.ok()) {
    auto tracked = TrackScans(set->time);
    if (!tracked.ok()) return tracked.status();
  }
  if (scan < 0) return false;
  if (!att.ok()) {
    ++epochs_without_heading_;
    return false;
  }
  if (options_.track && !IsDetected(static_cast<size_t>(scan))) {
    auto det = Detect(static_cast<size_t>(scan), true);  // the tracker skipped it: unreadable is an error naming the file
    if (!det.ok()) return det.status();
  }
  last_.scan = scan;
  last_.scan_offset_s = scans_[scan].time - set->time;
  last_.attitude = att.value();
  AttitudeAt(set->time, &last_.heading_source);
  // Buses into the antenna's ENU frame at the epoch's time (step 7).
  if (options_.track) {
    std::vector<perception::Box3> boxes = tracker_.Predict(set->time - scans_.front().time, &last_.track_ids);
    // The backward pass adds the buses the forward tracks do not hold.
    std::vector<int> back_ids;
    const std::vector<perception::Box3> back = BackwardBoxes(set->time, &back_ids);
    const size_t forward = boxes.size();
    for (size_t k = 0; k < back.size(); ++k) {
      bool held = false;
      for (size_t f = 0; f < forward && !held; ++f) {
        held = (boxes[f].center_m.head<2>() - back[k].center_m.head<2>()).norm() <= tracker_.options().gate_m;
      }
      if (held) continue;
      boxes.push_back(back[k]);
      last_.track_ids.push_back(back_ids[k]);
    }
    const Eigen::Vector3d world = WorldAntennaAt(set->time);
    for (perception::Box3& b : boxes) {
      b.center_m -= world;
      last_.buses_enu.push_back(b);
    }
  } else {
    auto buses = ScanBoxesAt(static_cast<size_t>(scan), set->time, att.value(), false);
    if (!buses.ok()) return buses.status();
    last_.buses_enu = std::move(buses.value());
  }
  // Possible buses of the epoch's own scan (not tracked), unless a bus is there already.
  if (detector_.options().bus.possible_min_length_m > 0.0) {
    auto possible = ScanBoxesAt(static_cast<size_t>(scan), set->time, att.value(), true);
    if (!possible.ok()) return possible.status();
    for (const perception::Box3& b : possible.value()) {
      bool held = false;
      for (const perception::Box3& bus : last_.buses_enu) {
        held = held || (bus.center_m.head<2>() - b.center_m.head<2>()).norm() <= bus.half_extent_m.x();
      }
      if (!held) last_.possible_enu.push_back(b);
    }
  }
  for (const perception::Box3& b : last_.buses_enu) {
    last_.edges.push_back(perception::ProjectTopEdge(b, classifier_.options().edge_step_deg * kDegToRad));
  }
  // Satellites with current geometry (steps 8-9).
  std::vector<size_t> index;
  for (size_t i = 0; i < set->meas.size(); ++i) {
    const Measurement& m = set->meas[i];
    if (!m.Modelled() || !(m.range_m > 0.0)) continue;
    perception::SatDirection s;
    s.sat = m.sat;
    s.azel = m.azel;
    s.cn0_dbhz = m.cn0_dbhz;
    last_.sats.push_back(s);
    index.push_back(i);
  }
  Profile(*set);  // unless Observe has
  last_.los = classifier_.Classify(last_.buses_enu, last_.sats);
  // Marked by the signal's C/N0 (behind a possible bus, or near a bus's
  // boundary): indices into last_.sats, and which of them are a possible bus's.
  std::vector<size_t> marked;
  std::vector<bool> by_possible;
  for (size_t k = 0; k < last_.sats.size(); ++k) {
    if (classifier_.ClassifyPossible(last_.possible_enu, last_.sats[k], cn0_profile_, &last_.los[k])) {
      marked.push_back(k);
      by_possible.push_back(true);
      ++possible_marks_;
    } else if (classifier_.ClassifyNearBoundary(last_.sats[k], cn0_profile_, &last_.los[k])) {
      marked.push_back(k);
      by_possible.push_back(false);
      ++near_boundary_marks_;
    }
  }
  for (size_t k = 0; k < index.size(); ++k) set->meas[index[k]].los = last_.los[k];
  // The pseudorange's word on them: late (reflected) or not.
  if (!marked.empty() && classifier_.options().possible.pseudorange_check && residuals_) {
    std::vector<size_t> meas_index, suspects, suspect_sat;  // suspect_sat: their indices into last_.sats
    for (size_t k : marked) meas_index.push_back(index[k]);
    for (size_t k = 0; k < last_.sats.size(); ++k) {
      if (last_.los[k].state == LosState::kLos && perception::LosClassifier::PossibleBlocks(last_.possible_enu, last_.sats[k])) {
        suspects.push_back(index[k]);
        suspect_sat.push_back(k);
      }
    }
    const bool strong = classifier_.options().possible.strong_min_excess_m > 0.0;
    const LidarNlosMarker::Residuals fix = residuals_(*set, meas_index, suspects, strong);
    const std::vector<double>& residual = fix.candidates;
    for (size_t j = 0; strong && j < suspects.size() && j < fix.suspects.size(); ++j) {
      LineOfSight& los = last_.los[suspect_sat[j]];
      if (classifier_.MarkStrongLate(fix.suspects[j], &los)) {
        set->meas[suspects[j]].los = los;
        ++possible_marks_;
        ++strong_late_marks_;
      }
    }
    for (size_t j = 0; j < marked.size(); ++j) {
      LineOfSight& los = last_.los[marked[j]];
      if (j >= residual.size() || !std::isfinite(residual[j])) {
        los.reason += j < fix.circular.size() && fix.circular[j]
                          ? " (pseudorange not tested: its constellation's other satellites are behind the "
                            "possible buses too)"
                          : " (pseudorange not tested: no fix of the other satellites)";
        ++possible_untested_;
        continue;
      }
      if (!classifier_.ConfirmLate(residual[j], &los)) {
        ++kept_by_pseudorange_;
        --(by_possible[j] ? possible_marks_ : near_boundary_marks_);
      }
      set->meas[meas_index[j]].los = los;
    }
  }
  for (size_t k = 0; k < index.size(); ++k) {
    const Measurement& m = set->meas[index[k]];
    if (marks_out != nullptr) marks_out->push_back(LosMark{set->time, m.sat, m.los.state, m.los.reason});
  }
  return true;
}

LidarNlosMarker::ResidualSource ResidualsAgainstOthers(const NavData* nav, const MeasurementOptions& measurement,
                                                       const SnapshotOptions& snapshot,
                                                       const ConsistencyOptions& consistency,
                                                       std::function<Eigen::Vector3d()> start) {
  return [nav, measurement, snapshot, consistency, start](const MeasurementSet& set,
                                                          const std::vector<size_t>& candidates,
                                                          const std::vector<size_t>& suspects, bool suspect_residuals) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    ConsistencyOptions options = consistency;
    options.suspect_residuals = suspect_residuals;
    LidarNlosMarker::Residuals out{std::vector<double>(candidates.size(), nan),
                                   std::vector<double>(suspects.size(), nan), std::vector<bool>(candidates.size(), false)};
    const ConsistencyResult fix =
        CandidateResiduals(*nav, measurement, snapshot, start(), set, candidates, options, suspects);
    for (size_t k = 0; k < candidates.size(); ++k) {
      if (fix.candidates[k].tested) out.candidates[k] = fix.candidates[k].residual_m;
      out.circular[k] = fix.candidates[k].circular;
    }
    for (size_t k = 0; k < suspects.size(); ++k) {
      if (fix.suspects[k].tested) out.suspects[k] = fix.suspects[k].residual_m;
    }
    return out;
  };
}

}  // namespace skygraph
