#include "apps/lidar_nlos.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "core/constants.h"
#include "core/line_reader.h"
#include "perception/scan_io.h"
#include "core/file_util.h"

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
  std::string v = detector.Validate();
  if (!v.empty()) return v;
  return los.Validate();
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
    }
  }
  if (!in.error().empty()) return Result<RigFlags>::Error(in.error());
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

LidarNlosMarker::LidarNlosMarker(const LidarNlosOptions& options)
    : options_(options), detector_(options.detector), classifier_([&] {
        perception::LosOptions los = options.los;
        perception::ParseNlosMethod(options.method, &los.method);
        return los;
      }()) {}

Result<std::unique_ptr<LidarNlosMarker>> LidarNlosMarker::Open(const LogPaths& log, const LidarNlosOptions& options) {
  using R = Result<std::unique_ptr<LidarNlosMarker>>;
  const std::string invalid = options.Validate();
  if (!invalid.empty()) return R::Error(invalid);
  if (log.lidar_index.empty()) return R::Error(log.dir + "/lidar/index.csv: missing (LiDAR NLOS marks need the log's lidar/)");
  std::unique_ptr<LidarNlosMarker> m(new LidarNlosMarker(options));
  auto scans = ReadLidarIndex(log.lidar_index);
  if (!scans.ok()) return scans.status();
  m->scans_ = std::move(scans.value());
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
  m->antenna_in_lidar_m_ = *rig.antenna_in_lidar_m;
  if (rig.static_heading_deg) m->static_heading_rad_ = *rig.static_heading_deg * kDegToRad;
  if (!log.pose.empty()) {
    auto p = ReadPoseCsv(log.pose);
    if (!p.ok()) return p.status();
    m->poses_ = std::move(p.value());
  }
  if (m->poses_.empty() && !m->static_heading_rad_) {
    return R::Error(log.dir + ": neither pose.csv nor --static_heading_deg in rig.flags: the heading is unknown");
  }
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

Result<perception::RigAttitude> LidarNlosMarker::AttitudeAt(GpsTime t) const {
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
    if (nearest != nullptr) return nearest->attitude;
  }
  if (static_heading_rad_) {
    perception::RigAttitude r;
    r.heading_rad = *static_heading_rad_;
    return r;
  }
  return Result<perception::RigAttitude>::Error("pose.csv has no attitude within " + std::to_string(options_.pose_max_gap_s) +
                                                " s of " + t.ToString() + " and rig.flags has no --static_heading_deg");
}

Result<const perception::DetectionResult*> LidarNlosMarker::Detections(size_t scan_index) {
  if (scan_index >= scans_.size()) return Result<const perception::DetectionResult*>::Error("scan index out of range");
  auto it = cache_.find(scan_index);
  if (it == cache_.end()) {
    auto scan = perception::ReadScan(scans_[scan_index].path);
    if (!scan.ok()) return scan.status();
    it = cache_.emplace(scan_index, detector_.Detect(scan.value().points)).first;
  }
  return &it->second;
}

Result<bool> LidarNlosMarker::Mark(MeasurementSet* set, std::vector<LosMark>* marks_out) {
  last_ = LidarEpochReport();
  last_.time = set->time;
  const int scan = MatchScan(set->time);
  if (scan < 0) return false;
  last_.scan = scan;
  last_.scan_offset_s = scans_[scan].time - set->time;
  auto det = Detections(static_cast<size_t>(scan));
  if (!det.ok()) return det.status();
  auto att = AttitudeAt(scans_[scan].time);
  if (!att.ok()) return att.status();
  last_.attitude = att.value();
  // Buses into the antenna's ENU frame (step 7).
  const Eigen::Matrix3d R_enu_lidar = perception::RotationEnuFromLidar(att.value());
  for (const perception::Detection& d : det.value()->detections) {
    if (d.bus) last_.buses_enu.push_back(perception::BoxToEnu(d.extended, antenna_in_lidar_m_, R_enu_lidar));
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
  last_.los = classifier_.Classify(last_.buses_enu, last_.sats);
  for (size_t k = 0; k < index.size(); ++k) {
    Measurement& m = set->meas[index[k]];
    m.los = last_.los[k];
    if (marks_out != nullptr) marks_out->push_back(LosMark{set->time, m.sat, m.los.state, m.los.reason});
  }
  return true;
}

}  // namespace skygraph
