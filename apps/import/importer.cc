#include "apps/import/importer.h"

#include <dirent.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>

#include "apps/import/bag_reader.h"
#include "apps/import/point_cloud2.h"
#include "apps/import/ros_message.h"
#include "core/file_util.h"
#include "core/line_reader.h"
#include "perception/scan_io.h"

extern char** environ;

namespace skygraph::import {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
// A per-point time above this many seconds is an absolute POSIX time (1973 on).
constexpr double kAbsoluteTimeThreshold_s = 1e8;

std::string Basename(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string Fmt(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string Fmt(const char* format, ...) {
  va_list args, copy;
  va_start(args, format);
  va_copy(copy, args);
  const int n = std::vsnprintf(nullptr, 0, format, copy);
  va_end(copy);
  std::string out(n > 0 ? static_cast<size_t>(n) : 0, '\0');
  if (n > 0) std::vsnprintf(out.data(), out.size() + 1, format, args);
  va_end(args);
  return out;
}

std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += Fmt("\\u%04x", c);
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// Copies a text file line by line (a .gz file is decompressed).
Status CopyText(const std::string& from, const std::string& to) {
  auto in = LineReader::Open(from);
  if (!in.ok()) return in.status();
  auto out = OutputFile::Open(to);
  if (!out.ok()) return out.status();
  std::string line;
  while (in.value()->Next(&line)) {
    std::fputs(line.c_str(), out.value()->get());
    std::fputc('\n', out.value()->get());
  }
  if (!in.value()->error().empty()) return Status::Error(in.value()->error());
  return out.value()->Close();
}

// Runs a program without a shell; its output goes to log_path.
Status RunProgram(const std::vector<std::string>& argv, const std::string& log_path) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0].c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    return Status::Error(argv[0] + ": cannot run: " + std::strerror(rc) + " (RTKLIB's convbin: Debian package rtklib)");
  }
  int wstatus = 0;
  if (::waitpid(pid, &wstatus, 0) < 0) return Status::Error(argv[0] + ": waitpid failed: " + std::strerror(errno));
  if (!WIFEXITED(wstatus) || WEXITSTATUS(wstatus) != 0) {
    return Status::Error(argv[0] + " failed (exit " + std::to_string(WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : -1) +
                         "); its output: " + log_path);
  }
  return Status::Ok();
}

bool IsNonEmptyFile(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return false;
  const bool non_empty = std::fgetc(f) != EOF;
  std::fclose(f);
  return non_empty;
}

// Counts the epochs of a RINEX 3 observation file written by convbin.
size_t CountRinex3Epochs(const std::string& path) {
  auto in = LineReader::Open(path);
  if (!in.ok()) return 0;
  size_t n = 0;
  std::string line;
  while (in.value()->Next(&line)) n += !line.empty() && line[0] == '>';
  return n;
}

GpsTime FromStamp(int64_t sec, int64_t nsec, int leap_s) { return GpsTime::FromUnixUtc(sec, nsec, leap_s); }

// GPS week of a GPS time of week, from an approximate GPST (the bag's record time).
GpsTime WithNearestWeek(double tow_s, const GpsTime& approx) {
  GpsTime best(approx.week(), tow_s);
  for (int dw : {-1, 1}) {
    const GpsTime c(approx.week() + dw, tow_s);
    if (std::abs(c - approx) < std::abs(best - approx)) best = c;
  }
  return best;
}

double WrapDegrees360(double deg) {
  double d = std::fmod(deg, 360.0);
  if (d < 0) d += 360.0;
  return d;
}

struct TruthRow {
  GpsTime time;
  double lat_deg, lon_deg, height_m;
};
struct PoseRow {
  GpsTime time;
  double roll_deg, pitch_deg, heading_deg;
};
struct ScanRow {
  GpsTime time;
  std::string file;
};

// A truth or pose topic read by the definition in the bag.
struct SchemaTopic {
  std::string role;  // "truth" or "pose"
  const BagTopic* topic = nullptr;
  std::unique_ptr<MessageSchema> schema;
  enum class Time { kNovatel, kHeaderStamp, kUbloxItow, kRecord } time = Time::kRecord;
};

const std::vector<std::string> kTruthTypes = {"novatel_msgs/INSPVAX", "novatel_msgs/BESTPOS", "sensor_msgs/NavSatFix",
                                              "ublox_msgs/NavPVT"};
const std::vector<std::string> kPoseTypes = {"novatel_msgs/INSPVAX", "nav_msgs/Odometry", "geometry_msgs/PoseStamped"};

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

std::vector<std::string> FieldsFor(const std::string& role, const std::string& type) {
  if (role == "truth") {
    if (type == "sensor_msgs/NavSatFix") return {"latitude", "longitude", "altitude", "status.status"};
    if (type == "ublox_msgs/NavPVT") return {"iTOW", "lat", "lon", "height", "flags"};
    return {"latitude", "longitude", "altitude"};
  }
  if (type == "novatel_msgs/INSPVAX") return {"roll", "pitch", "azimuth"};
  if (type == "nav_msgs/Odometry") {
    return {"pose.pose.orientation.w", "pose.pose.orientation.x", "pose.pose.orientation.y", "pose.pose.orientation.z"};
  }
  return {"pose.orientation.w", "pose.orientation.x", "pose.orientation.y", "pose.orientation.z"};
}

Result<SchemaTopic> PrepareSchemaTopic(const BagReader& bags, const std::string& role, const std::string& name) {
  using R = Result<SchemaTopic>;
  SchemaTopic st;
  st.role = role;
  st.topic = bags.Find(name);
  if (st.topic == nullptr) return R::Error(bags.Names() + ": no topic " + name + " (--" + role + "_topic)");
  const std::vector<std::string>& allowed = role == "truth" ? kTruthTypes : kPoseTypes;
  if (std::find(allowed.begin(), allowed.end(), st.topic->datatype) == allowed.end()) {
    return R::Error(bags.Names() + ": topic " + name + " has type " + st.topic->datatype + ": unknown message type for --" +
                    role + "_topic (known: " + Join(allowed) + ")");
  }
  auto schema = MessageSchema::Parse(st.topic->datatype, st.topic->definition);
  if (!schema.ok()) return R::Error(bags.Names() + ": topic " + name + ": " + schema.message());
  st.schema = std::make_unique<MessageSchema>(std::move(schema.value()));
  if (Status s = st.schema->Require(FieldsFor(role, st.topic->datatype)); !s.ok()) {
    return R::Error(bags.Names() + ": topic " + name + ": " + s.message());
  }
  if (st.topic->datatype == "ublox_msgs/NavPVT") {
    st.time = SchemaTopic::Time::kUbloxItow;
  } else if (st.schema->HasScalar("header.gps_week") && st.schema->HasScalar("header.gps_week_seconds")) {
    st.time = SchemaTopic::Time::kNovatel;
  } else if (st.schema->HasScalar("header.stamp")) {
    st.time = SchemaTopic::Time::kHeaderStamp;
  }
  return st;
}

std::string TimeSourceName(SchemaTopic::Time t) {
  switch (t) {
    case SchemaTopic::Time::kNovatel: return "NovAtel header gps_week + gps_week_seconds [ms] (GPST)";
    case SchemaTopic::Time::kHeaderStamp: return "header.stamp (UTC)";
    case SchemaTopic::Time::kUbloxItow: return "iTOW [ms] (GPST), week from the bag time";
    default: return "bag record time (UTC)";
  }
}

Result<GpsTime> MessageTime(const SchemaTopic& st, const DecodedMessage& m, const BagRecord& r, int leap_s) {
  const GpsTime record = FromStamp(r.record_sec, r.record_nsec, leap_s);
  switch (st.time) {
    case SchemaTopic::Time::kNovatel: {
      auto week = m.Number("header.gps_week");
      auto ms = m.Number("header.gps_week_seconds");
      if (!week.ok()) return week.status();
      if (!ms.ok()) return ms.status();
      return GpsTime(static_cast<int>(week.value()), ms.value() * 1e-3);
    }
    case SchemaTopic::Time::kHeaderStamp: {
      auto stamp = m.Time("header.stamp");
      if (!stamp.ok()) return stamp.status();
      return FromStamp(stamp.value().sec, stamp.value().nsec, leap_s);
    }
    case SchemaTopic::Time::kUbloxItow: {
      auto itow = m.Number("iTOW");
      if (!itow.ok()) return itow.status();
      return WithNearestWeek(itow.value() * 1e-3, record);
    }
    default:
      return record;
  }
}

// One truth row; nullopt for a message without a valid fix.
Result<std::optional<TruthRow>> DecodeTruth(const std::string& type, const DecodedMessage& m, GpsTime t) {
  using R = Result<std::optional<TruthRow>>;
  TruthRow row{t, 0, 0, 0};
  auto num = [&](const char* path, double* v) -> Status {
    auto r = m.Number(path);
    if (!r.ok()) return r.status();
    *v = r.value();
    return Status::Ok();
  };
  if (type == "ublox_msgs/NavPVT") {
    double flags = 0, lat = 0, lon = 0, h = 0;
    const std::pair<const char*, double*> fields[] = {{"flags", &flags}, {"lat", &lat}, {"lon", &lon}, {"height", &h}};
    for (const auto& [p, v] : fields) {
      if (Status s = num(p, v); !s.ok()) return s;
    }
    if ((static_cast<uint32_t>(flags) & 1u) == 0) return std::optional<TruthRow>();  // gnssFixOK
    row.lat_deg = lat * 1e-7;
    row.lon_deg = lon * 1e-7;
    row.height_m = h * 1e-3;  // height above the ellipsoid, mm
    return std::optional<TruthRow>(row);
  }
  const std::pair<const char*, double*> fields[] = {
      {"latitude", &row.lat_deg}, {"longitude", &row.lon_deg}, {"altitude", &row.height_m}};
  for (const auto& [p, v] : fields) {
    if (Status s = num(p, v); !s.ok()) return s;
  }
  if (type == "sensor_msgs/NavSatFix") {
    double status = 0;
    if (Status s = num("status.status", &status); !s.ok()) return s;
    if (status < 0) return std::optional<TruthRow>();  // STATUS_NO_FIX
  } else if (m.Has("undulation")) {
    // NovAtel: altitude is above mean sea level; + undulation = above the WGS84 ellipsoid.
    double n = 0;
    if (Status s = num("undulation", &n); !s.ok()) return s;
    row.height_m += n;
  }
  if (!std::isfinite(row.lat_deg) || !std::isfinite(row.lon_deg) || !std::isfinite(row.height_m)) {
    return std::optional<TruthRow>();
  }
  return R(std::optional<TruthRow>(row));
}

Result<std::optional<PoseRow>> DecodePose(const std::string& type, const DecodedMessage& m, GpsTime t) {
  using R = Result<std::optional<PoseRow>>;
  PoseRow row{t, 0, 0, 0};
  if (type == "novatel_msgs/INSPVAX") {
    auto roll = m.Number("roll"), pitch = m.Number("pitch"), azimuth = m.Number("azimuth");
    if (!roll.ok()) return roll.status();
    if (!pitch.ok()) return pitch.status();
    if (!azimuth.ok()) return azimuth.status();
    // SPAN: roll about the forward axis (right side down positive), pitch
    // about the lateral axis (nose up positive), azimuth clockwise from north.
    row.roll_deg = roll.value();
    row.pitch_deg = pitch.value();
    row.heading_deg = WrapDegrees360(azimuth.value());
  } else {
    const std::string base = type == "nav_msgs/Odometry" ? "pose.pose.orientation." : "pose.orientation.";
    double q[4];
    const char* names[4] = {"w", "x", "y", "z"};
    for (int i = 0; i < 4; ++i) {
      auto v = m.Number(base + names[i]);
      if (!v.ok()) return v.status();
      q[i] = v.value();
    }
    const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(norm > 0.5 && norm < 1.5)) return std::optional<PoseRow>();  // not an orientation (e.g. all zero)
    const Attitude a = AttitudeFromEnuQuaternion(q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm);
    row.roll_deg = a.roll_deg;
    row.pitch_deg = a.pitch_deg;
    row.heading_deg = a.heading_deg;
  }
  if (!std::isfinite(row.roll_deg) || !std::isfinite(row.pitch_deg) || !std::isfinite(row.heading_deg)) {
    return std::optional<PoseRow>();
  }
  return R(std::optional<PoseRow>(row));
}

std::string TowText(const GpsTime& t) { return Fmt("%d,%.6f", t.week(), t.tow_s()); }

}  // namespace

bool LogDirInUse(const std::string& dir) {
  if (!IsDir(dir)) return PathExists(dir);
  std::unique_ptr<DIR, int (*)(DIR*)> d(::opendir(dir.c_str()), ::closedir);
  if (!d) return true;
  while (dirent* e = ::readdir(d.get())) {
    if (std::strcmp(e->d_name, ".") != 0 && std::strcmp(e->d_name, "..") != 0) return true;
  }
  return false;
}

std::string ImportOptions::Validate() const {
  if (out_dir.empty()) return "--out=LOGDIR is required";
  if (bags.empty() && obs.empty() && ubx.empty()) return "nothing to import: give --bag, --obs or --ubx";
  if (obs.empty() && ubx.empty()) return "a log needs GNSS observations: give --obs (with --nav) or --ubx";
  if (!obs.empty() && !ubx.empty()) return "--obs and --ubx both give the observations: choose one";
  if (!obs.empty() && nav.empty()) return "--obs needs --nav (a log needs a navigation file)";
  if (bags.empty() && (!truth_topic.empty() || !pose_topic.empty())) return "--truth_topic and --pose_topic need --bag";
  if (lidar_stamp != "start" && lidar_stamp != "middle" && lidar_stamp != "end") {
    return "--lidar_stamp must be start, middle or end (got '" + lidar_stamp + "')";
  }
  if (!(lidar_rate_hz > 0.0 && lidar_rate_hz <= 100.0)) return "--lidar_rate_hz must be in (0, 100]";
  if (antenna_in_lidar_m && !antenna_calibration.empty()) {
    return "--antenna_in_lidar_m and --antenna_calibration both give the extrinsic: choose one";
  }
  if (antenna_in_lidar_m && !antenna_in_lidar_m->allFinite()) return "--antenna_in_lidar_m must be finite";
  if (ego_box_m) {
    const auto& b = *ego_box_m;
    if (!(b[0] < b[3] && b[1] < b[4] && b[2] < b[5])) return "--ego_box_m: need xmin < xmax, ymin < ymax, zmin < zmax";
  }
  if (utc_to_gpst_s && (*utc_to_gpst_s < 0 || *utc_to_gpst_s > 100)) return "--utc_to_gpst_s must be in 0..100";
  if (lidar_model.find('\n') != std::string::npos) return "--lidar_model must be one line";
  return "";
}

Attitude AttitudeFromEnuQuaternion(double w, double x, double y, double z) {
  // ZYX Euler angles of R_enu_vehicle = Rz(yaw) Ry(pitch_y) Rx(roll); the log's
  // heading is clockwise from north (90 deg - yaw), its pitch nose-up (-pitch_y).
  const double yaw = std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
  const double sin_pitch = std::clamp(2.0 * (w * y - z * x), -1.0, 1.0);
  const double pitch_y = std::asin(sin_pitch);
  const double roll = std::atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y));
  Attitude a;
  a.roll_deg = roll * kRadToDeg;
  a.pitch_deg = -pitch_y * kRadToDeg;
  a.heading_deg = WrapDegrees360(90.0 - yaw * kRadToDeg);
  return a;
}

Result<std::optional<int>> LeapSecondsFromNavHeaders(const std::vector<std::string>& nav_files, std::string* source) {
  using R = Result<std::optional<int>>;
  std::optional<int> found;
  for (const std::string& path : nav_files) {
    auto in = LineReader::Open(path);
    if (!in.ok()) return in.status();
    std::string line;
    bool beidou = false;
    while (in.value()->Next(&line)) {
      const std::string label = line.size() > 60 ? line.substr(60) : "";
      if (label.rfind("RINEX VERSION / TYPE", 0) == 0) {
        // RINEX 3: column 41 is the system of a single-system file ('C': BeiDou).
        beidou = line.size() > 40 && line[40] == 'C';
      } else if (label.rfind("LEAP SECONDS", 0) == 0) {
        char* end = nullptr;
        const std::string field = line.substr(0, 6);
        const long v = std::strtol(field.c_str(), &end, 10);
        if (end == field.c_str()) return R::Error(in.value()->Where("LEAP SECONDS: expected an integer in columns 1-6"));
        // RINEX 3.04: "BDS" in columns 55-57 also marks BeiDou time.
        const bool bds = beidou || (line.size() >= 57 && line.substr(54, 3) == "BDS");
        const int gpst_minus_utc = static_cast<int>(v) + (bds ? static_cast<int>(kBdtSecondsOffset) : 0);
        if (found && *found != gpst_minus_utc) {
          return R::Error(in.value()->Where("LEAP SECONDS gives GPST - UTC = " + std::to_string(gpst_minus_utc) +
                                            " s, " + *source + " gave " + std::to_string(*found) + " s"));
        }
        if (!found) {
          found = gpst_minus_utc;
          *source = in.value()->Where("LEAP SECONDS") + (bds ? " (BDT - UTC + 14 s)" : "");
        }
      } else if (label.rfind("END OF HEADER", 0) == 0) {
        break;
      }
    }
    if (!in.value()->error().empty()) return R::Error(in.value()->error());
  }
  return found;
}

Result<Eigen::Vector3d> ReadAntennaCalibration(const std::string& path) {
  using R = Result<Eigen::Vector3d>;
  auto in = LineReader::Open(path);
  if (!in.ok()) return in.status();
  std::vector<double> numbers;
  std::string line;
  while (in.value()->Next(&line)) {
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line = line.substr(0, hash);
    for (char& c : line) {
      if (c == ',' || c == '[' || c == ']' || c == ';' || c == '\t') c = ' ';
    }
    const char* p = line.c_str();
    while (*p != '\0') {
      while (*p == ' ') ++p;
      if (*p == '\0') break;
      char* end = nullptr;
      const double v = std::strtod(p, &end);
      if (end == p || !std::isfinite(v)) {
        return R::Error(in.value()->Where("expected numbers of T_lidar_antenna, found '" + std::string(p) + "'"));
      }
      numbers.push_back(v);
      p = end;
    }
  }
  if (!in.value()->error().empty()) return R::Error(in.value()->error());
  if (numbers.size() != 12 && numbers.size() != 16) {
    return R::Error(path + ": expected T_lidar_antenna as 12 (3x4) or 16 (4x4) numbers, found " +
                    std::to_string(numbers.size()));
  }
  if (numbers.size() == 16 && (numbers[12] != 0 || numbers[13] != 0 || numbers[14] != 0 || numbers[15] != 1)) {
    return R::Error(path + ": the last row of a 4x4 T_lidar_antenna must be 0 0 0 1");
  }
  return Eigen::Vector3d(numbers[3], numbers[7], numbers[11]);
}

Result<ImportReport> Import(const ImportOptions& options) {
  using R = Result<ImportReport>;
  if (const std::string v = options.Validate(); !v.empty()) return R::Error(v);
  const std::string& out = options.out_dir;
  if (LogDirInUse(out)) return R::Error(out + ": exists and is not empty (choose a new log directory)");
  if (!MakeDirs(out + "/gnss")) return R::Error(out + "/gnss: cannot create");
  ImportReport report;

  // The rig, first: a bad calibration file stops the run before any work.
  // (a plain vector and a flag: GCC 12 warns about an optional Eigen vector here)
  bool have_antenna = options.antenna_in_lidar_m.has_value();
  Eigen::Vector3d antenna = options.antenna_in_lidar_m.value_or(Eigen::Vector3d::Zero());
  if (!options.antenna_calibration.empty()) {
    auto a = ReadAntennaCalibration(options.antenna_calibration);
    if (!a.ok()) return a.status();
    antenna = a.value();
    have_antenna = true;
  }

  // GNSS: the RINEX pair copied, or the UBX file converted by convbin.
  std::vector<std::string> nav_out;
  if (!options.obs.empty()) {
    if (Status s = CopyText(options.obs, out + "/gnss/obs.rnx"); !s.ok()) return s;
    report.gnss_files.push_back("gnss/obs.rnx");
  } else {
    if (!IsFile(options.ubx)) return R::Error(options.ubx + ": no such file");
    const std::string obs = out + "/gnss/obs.rnx", nav = out + "/gnss/nav.rnx";
    std::vector<std::string> argv = {options.convbin, "-r", "ubx", "-v", "3.04", "-od", "-os", "-oi", "-ot", "-ol",
                                     "-o", obs};
    if (options.nav.empty()) {
      argv.push_back("-n");
      argv.push_back(nav);
    }
    argv.push_back(options.ubx);
    if (Status s = RunProgram(argv, out + "/convbin.log"); !s.ok()) return s;
    if (!IsNonEmptyFile(obs) || CountRinex3Epochs(obs) == 0) {
      return R::Error(options.ubx + ": convbin wrote no observation epoch (no RXM-RAWX in the file?); see " + out +
                      "/convbin.log");
    }
    report.gnss_files.push_back("gnss/obs.rnx");
    if (options.nav.empty()) {
      if (!IsNonEmptyFile(nav)) {
        return R::Error(options.ubx + ": convbin wrote no ephemeris (no RXM-SFRBX subframes); give --nav; see " + out +
                        "/convbin.log");
      }
      nav_out.push_back(nav);
      report.gnss_files.push_back("gnss/nav.rnx");
    }
  }
  for (size_t i = 0; i < options.nav.size(); ++i) {
    // One file is gnss/nav.rnx; several keep their names (the log reader then merges every navigation file).
    std::string name = options.nav.size() == 1 ? "nav.rnx" : Basename(options.nav[i]);
    if (name.size() > 3 && name.compare(name.size() - 3, 3, ".gz") == 0) name.resize(name.size() - 3);
    if (name == "obs.rnx" || (options.nav.size() > 1 && name == "nav.rnx")) name = "nav_" + std::to_string(i + 1) + ".rnx";
    if (IsFile(out + "/gnss/" + name)) return R::Error(options.nav[i] + ": two navigation files named " + name);
    if (Status s = CopyText(options.nav[i], out + "/gnss/" + name); !s.ok()) return s;
    nav_out.push_back(out + "/gnss/" + name);
    report.gnss_files.push_back("gnss/" + name);
  }

  // GPST - UTC.
  std::string nav_source;
  auto nav_leap = LeapSecondsFromNavHeaders(options.nav.empty() ? nav_out : options.nav, &nav_source);
  if (!nav_leap.ok()) return nav_leap.status();

  std::unique_ptr<BagReader> bags;
  if (!options.bags.empty()) {
    auto b = BagReader::Open(options.bags);
    if (!b.ok()) return b.status();
    bags = std::move(b.value());
  }
  // The first message of the bags dates the table look-up.
  const std::optional<int64_t> first_unix_s = bags ? bags->FirstRecordSec() : std::nullopt;
  if (first_unix_s) report.table_leap_s = LeapSecondsAtUnixUtc(*first_unix_s);
  if (options.utc_to_gpst_s) {
    report.utc_to_gpst_s = *options.utc_to_gpst_s;
    report.leap_source = "--utc_to_gpst_s";
  } else if (nav_leap.value()) {
    report.utc_to_gpst_s = *nav_leap.value();
    report.leap_source = nav_source;
  } else {
    const int64_t at = first_unix_s.value_or(0);
    report.utc_to_gpst_s = first_unix_s ? *report.table_leap_s : 0;
    const CalendarTime c = GpsTime::FromUnixUtc(at, 0, 0).ToCalendar();
    report.leap_source = first_unix_s ? Fmt("leap second table at %04d-%02d-%02d (UTC)", c.year, c.month, c.day)
                                      : "none needed (no bag)";
  }
  if (report.table_leap_s && *report.table_leap_s != report.utc_to_gpst_s) {
    report.warnings.push_back(Fmt("GPST - UTC = %d s (%s) differs from the leap second table's %d s at the bag's start",
                                  report.utc_to_gpst_s, report.leap_source.c_str(), *report.table_leap_s));
  }
  const int leap = report.utc_to_gpst_s;

  std::vector<ScanRow> scans;
  std::vector<TruthRow> truth;
  std::vector<PoseRow> poses;
  if (bags) {
    std::vector<std::string> topics;
    if (!options.lidar_topic.empty()) {
      const BagTopic* t = bags->Find(options.lidar_topic);
      if (t == nullptr) return R::Error(bags->Names() + ": no topic " + options.lidar_topic + " (--lidar_topic)");
      if (t->datatype != "sensor_msgs/PointCloud2") {
        return R::Error(bags->Names() + ": topic " + options.lidar_topic + " has type " + t->datatype +
                        ": --lidar_topic takes sensor_msgs/PointCloud2");
      }
      topics.push_back(t->topic);
      report.lidar.topic = t->topic;
      report.lidar.datatype = t->datatype;
      report.lidar.time_source = "header.stamp (UTC) as the " + options.lidar_stamp + " of the turn";
      if (!MakeDirs(out + "/lidar")) return R::Error(out + "/lidar: cannot create");
    }
    std::map<std::string, SchemaTopic> schema_topics;  // by role
    for (const auto& [role, name] : {std::pair<std::string, std::string>{"truth", options.truth_topic},
                                     {"pose", options.pose_topic}}) {
      if (name.empty()) continue;
      auto st = PrepareSchemaTopic(*bags, role, name);
      if (!st.ok()) return st.status();
      TopicReport& tr = role == "truth" ? report.truth : report.pose;
      tr.topic = name;
      tr.datatype = st.value().topic->datatype;
      tr.time_source = TimeSourceName(st.value().time);
      if (std::find(topics.begin(), topics.end(), name) == topics.end()) topics.push_back(name);
      schema_topics.emplace(role, std::move(st.value()));
    }
    if (topics.empty()) return R::Error("--bag given without any topic to import (--lidar_topic, --truth_topic, --pose_topic)");

    const double period_s = 1.0 / options.lidar_rate_hz;
    std::string time_field_seen;
    Status s = bags->Visit(topics, [&](const BagRecord& r) -> Status {
      const std::string where = r.bag + ": topic " + r.topic + ": message index " + std::to_string(r.index) + ": ";
      if (r.topic == options.lidar_topic && r.cloud != nullptr) {
        ++report.lidar.messages;
        auto converted = ConvertPointCloud2(*r.cloud);
        if (!converted.ok()) return Status::Error(where + "malformed PointCloud2: " + converted.message());
        ConvertedCloud& c = converted.value();
        report.points_nonfinite_dropped += c.scan.nonfinite_dropped;
        if (c.scan.points.empty()) {
          ++report.lidar.skipped;
          return Status::Ok();
        }
        GpsTime index_time;
        if (!c.point_time_s.empty()) {
          const auto [lo, hi] = std::minmax_element(c.point_time_s.begin(), c.point_time_s.end());
          const double t_min = *lo, t_max = *hi, mid = 0.5 * (t_min + t_max);
          std::string field = c.time_field;
          if (t_min > kAbsoluteTimeThreshold_s) {
            // Absolute POSIX times: the turn is where its points are, whatever the stamp says.
            const double whole = std::floor(mid);
            index_time = FromStamp(static_cast<int64_t>(whole), std::llround((mid - whole) * 1e9), leap);
            field += " (absolute)";
          } else {
            const GpsTime stamp = FromStamp(r.stamp_sec, r.stamp_nsec, leap);
            // start: the times are relative to the stamp; end: the last point is at
            // the stamp; middle: the middle of the turn is.
            const double stamp_at_s = options.lidar_stamp == "start" ? 0.0
                                      : options.lidar_stamp == "end" ? t_max
                                                                     : mid;
            index_time = stamp + (mid - stamp_at_s);
          }
          if (!time_field_seen.empty() && time_field_seen != field) {
            return Status::Error(where + "per-point time '" + field + "' after scans with '" + time_field_seen + "'");
          }
          time_field_seen = field;
          c.scan.time_s.reserve(c.point_time_s.size());
          for (double t : c.point_time_s) c.scan.time_s.push_back(static_cast<float>(t - mid));
        } else {
          const GpsTime stamp = FromStamp(r.stamp_sec, r.stamp_nsec, leap);
          index_time = stamp + (options.lidar_stamp == "start" ? 0.5 * period_s
                                : options.lidar_stamp == "end" ? -0.5 * period_s
                                                               : 0.0);
        }
        const std::string file = Fmt("%06zu.pcd", report.lidar.written);
        if (Status w = perception::WritePcdBinary(out + "/lidar/" + file, c.scan); !w.ok()) return w;
        ++report.lidar.written;
        report.points_written += c.scan.points.size();
        scans.push_back(ScanRow{index_time, file});
        return Status::Ok();
      }
      for (auto& [role, st] : schema_topics) {
        if (st.topic->topic != r.topic || r.bytes == nullptr) continue;
        TopicReport& tr = role == "truth" ? report.truth : report.pose;
        ++tr.messages;
        auto m = st.schema->Decode(r.bytes->data(), r.bytes->size());
        if (!m.ok()) return Status::Error(where + m.message());
        auto t = MessageTime(st, m.value(), r, leap);
        if (!t.ok()) return Status::Error(where + t.message());
        if (role == "truth") {
          auto row = DecodeTruth(st.topic->datatype, m.value(), t.value());
          if (!row.ok()) return Status::Error(where + row.message());
          if (row.value()) {
            truth.push_back(*row.value());
            ++tr.written;
          } else {
            ++tr.skipped;
          }
        } else {
          auto row = DecodePose(st.topic->datatype, m.value(), t.value());
          if (!row.ok()) return Status::Error(where + row.message());
          if (row.value()) {
            poses.push_back(*row.value());
            ++tr.written;
          } else {
            ++tr.skipped;
          }
        }
      }
      return Status::Ok();
    });
    if (!s.ok()) return s;
    report.lidar_time_field = time_field_seen;
    for (const TopicReport* tr : {&report.lidar, &report.truth, &report.pose}) {
      if (!tr->topic.empty() && tr->messages == 0) {
        return R::Error(bags->Names() + ": topic " + tr->topic + " has no message");
      }
    }
    if (!options.lidar_topic.empty() && report.lidar.written == 0) {
      return R::Error(bags->Names() + ": topic " + options.lidar_topic + ": no scan with a finite point");
    }
  }

  // The tables, in time order.
  auto by_time = [](const auto& a, const auto& b) { return a.time < b.time; };
  std::stable_sort(scans.begin(), scans.end(), by_time);
  std::stable_sort(truth.begin(), truth.end(), by_time);
  std::stable_sort(poses.begin(), poses.end(), by_time);
  auto write_table = [&](const std::string& path, const std::string& header, const std::vector<std::string>& rows) -> Status {
    auto f = OutputFile::Open(path);
    if (!f.ok()) return f.status();
    std::fputs((header + "\n").c_str(), f.value()->get());
    for (const std::string& row : rows) std::fputs((row + "\n").c_str(), f.value()->get());
    return f.value()->Close();
  };
  if (!options.lidar_topic.empty() && bags) {
    std::vector<std::string> rows;
    for (const ScanRow& s : scans) rows.push_back(TowText(s.time) + "," + s.file);
    if (Status s = write_table(out + "/lidar/index.csv", "gps_week,gps_tow_s,file", rows); !s.ok()) return s;
    report.first_scan = scans.front().time;
    report.last_scan = scans.back().time;
  }
  if (!options.truth_topic.empty()) {
    std::vector<std::string> rows;
    for (const TruthRow& t : truth) rows.push_back(TowText(t.time) + Fmt(",%.9f,%.9f,%.4f", t.lat_deg, t.lon_deg, t.height_m));
    if (Status s = write_table(out + "/truth.csv", "gps_week,gps_tow_s,lat_deg,lon_deg,height_m", rows); !s.ok()) return s;
  }
  if (!options.pose_topic.empty()) {
    std::vector<std::string> rows;
    for (const PoseRow& p : poses) rows.push_back(TowText(p.time) + Fmt(",%.6f,%.6f,%.6f", p.roll_deg, p.pitch_deg, p.heading_deg));
    if (Status s = write_table(out + "/pose.csv", "gps_week,gps_tow_s,roll_deg,pitch_deg,heading_deg", rows); !s.ok()) return s;
  }

  // rig.flags
  {
    auto f = OutputFile::Open(out + "/rig.flags");
    if (!f.ok()) return f.status();
    std::FILE* fp = f.value()->get();
    std::fprintf(fp, "# written by skygraph_import (docs/skygraph_import.md)\n");
    if (have_antenna) std::fprintf(fp, "--antenna_in_lidar_m=%.4f,%.4f,%.4f\n", antenna.x(), antenna.y(), antenna.z());
    if (options.static_heading_deg) std::fprintf(fp, "--static_heading_deg=%.6f\n", *options.static_heading_deg);
    if (!options.lidar_model.empty()) std::fprintf(fp, "--lidar_model=%s\n", options.lidar_model.c_str());
    if (options.ego_box_m) {
      const auto& b = *options.ego_box_m;
      std::fprintf(fp, "--ego_box_m=%g,%g,%g,%g,%g,%g\n", b[0], b[1], b[2], b[3], b[4], b[5]);
    }
    if (options.lidar_height_m) std::fprintf(fp, "--lidar_height_m=%g\n", *options.lidar_height_m);
    if (!options.lidar_topic.empty() && bags) std::fprintf(fp, "--lidar_rate_hz=%g\n", options.lidar_rate_hz);
    std::fprintf(fp, "--utc_to_gpst_s=%d    # GPST - UTC applied to the ROS stamps: %s\n", report.utc_to_gpst_s,
                 report.leap_source.c_str());
    if (Status s = f.value()->Close(); !s.ok()) return s;
  }

  // import.json: what was read, written and dropped.
  {
    auto f = OutputFile::Open(out + "/import.json");
    if (!f.ok()) return f.status();
    std::string j = "{\n";
    std::string bag_list;
    for (const std::string& b : options.bags) bag_list += (bag_list.empty() ? "" : ", ") + JsonString(b);
    j += "  \"bags\": [" + bag_list + "],\n";
    j += "  \"obs\": " + JsonString(options.obs) + ",\n  \"ubx\": " + JsonString(options.ubx) + ",\n";
    std::string gnss;
    for (const std::string& g : report.gnss_files) gnss += (gnss.empty() ? "" : ", ") + JsonString(g);
    j += "  \"gnss_files\": [" + gnss + "],\n";
    j += Fmt("  \"utc_to_gpst_s\": %d,\n", report.utc_to_gpst_s);
    j += "  \"leap_source\": " + JsonString(report.leap_source) + ",\n";
    j += "  \"table_leap_s\": " + (report.table_leap_s ? std::to_string(*report.table_leap_s) : std::string("null")) + ",\n";
    auto topic_json = [&](const char* name, const TopicReport& t) {
      j += std::string("  \"") + name + "\": {\"topic\": " + JsonString(t.topic) + ", \"datatype\": " + JsonString(t.datatype) +
           Fmt(", \"messages\": %zu, \"written\": %zu, \"skipped\": %zu", t.messages, t.written, t.skipped) +
           ", \"time_source\": " + JsonString(t.time_source) + "},\n";
    };
    topic_json("lidar", report.lidar);
    topic_json("truth", report.truth);
    topic_json("pose", report.pose);
    j += "  \"lidar_stamp\": " + JsonString(options.lidar_stamp) + ",\n";
    j += "  \"lidar_time_field\": " + JsonString(report.lidar_time_field) + ",\n";
    j += Fmt("  \"points_written\": %zu,\n  \"points_nonfinite_dropped\": %zu,\n", report.points_written,
             report.points_nonfinite_dropped);
    j += "  \"first_scan\": " + (report.first_scan ? JsonString(TowText(*report.first_scan)) : std::string("null")) + ",\n";
    j += "  \"last_scan\": " + (report.last_scan ? JsonString(TowText(*report.last_scan)) : std::string("null")) + ",\n";
    std::string warnings;
    for (const std::string& w : report.warnings) warnings += (warnings.empty() ? "" : ", ") + JsonString(w);
    j += "  \"warnings\": [" + warnings + "]\n}\n";
    std::fputs(j.c_str(), f.value()->get());
    if (Status s = f.value()->Close(); !s.ok()) return s;
  }
  return report;
}

}  // namespace skygraph::import
