#include "apps/montecarlo.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cctype>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <memory>
#include <set>

#include <nlohmann/json.hpp>

#include "apps/log_reader.h"
#include "apps/run_summary.h"
#include "apps/sim/family.h"
#include "apps/sim/scene.h"
#include "apps/sim/simulator.h"
#include "apps/solve_pipeline.h"
#include "core/constants.h"
#include "core/file_util.h"
#include "core/line_reader.h"

namespace skygraph {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

constexpr double kZ95 = 1.959963984540054;  // two-sided 95 % normal quantile
constexpr double kScanMatch_s = 0.05;       // a scan serves the epoch within this
constexpr double kMovingSpeed_mps = 0.05;   // the rig moves faster than this

std::string Fmt(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string Fmt(const char* format, ...) {
  char buffer[1024];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buffer, sizeof(buffer), format, args);
  va_end(args);
  return buffer;
}

double WrapDeg(double a) {
  a = std::fmod(a + 180.0, 360.0);
  if (a < 0.0) a += 360.0;
  return a - 180.0;
}

// DIR/scenes/seed_NNNN/misses.csv: every bus-scan missed (a bus with >=
// min_visible_points and no bus detection on it) and every false bus, with
// the detection that holds most of the bus and the detector's reason.
constexpr const char* kMissesHeader =
    "scan,what,object_id,distance_m,visible_points,moving,occluded_fraction,end_on,cluster_points,cx_m,cy_m,"
    "length_m,width_m,height_m,top_above_ground_m,view,reason";

// A free-text field of misses.csv: its commas become semicolons (every
// field stays unquoted, for awk and cut).
std::string UnquotedField(std::string s) {
  std::replace(s.begin(), s.end(), ',', ';');
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

// Counts by key, the largest first (ties by key).
std::vector<std::pair<int, std::string>> ByCount(const std::map<std::string, int>& counts) {
  std::vector<std::pair<int, std::string>> out;
  for (const auto& [key, n] : counts) out.push_back({n, key});
  std::sort(out.begin(), out.end(),
            [](const auto& a, const auto& b) { return a.first != b.first ? a.first > b.first : a.second < b.second; });
  return out;
}

// A reason with its numbers as N ("length N m < N with one end cut"; a
// digit that ends a word, as in C/N0, stays): the key under which misses
// are counted.
std::string ReasonKey(const std::string& reason) {
  std::string key;
  for (size_t i = 0; i < reason.size();) {
    const bool sign = (reason[i] == '-' || reason[i] == '+') && i + 1 < reason.size() &&
                      std::isdigit(static_cast<unsigned char>(reason[i + 1])) &&
                      (i == 0 || reason[i - 1] == ' ');
    const bool in_word = i > 0 && std::isalpha(static_cast<unsigned char>(reason[i - 1]));  // "C/N0" stays
    if ((std::isdigit(static_cast<unsigned char>(reason[i])) && !in_word) || sign) {
      key += 'N';
      ++i;
      while (i < reason.size() && (std::isdigit(static_cast<unsigned char>(reason[i])) || reason[i] == '.')) ++i;
    } else {
      key += reason[i++];
    }
  }
  return key;
}

// Milliseconds of the week: the key of an epoch (all files write %.3f).
int64_t TowKey(double tow_s) { return static_cast<int64_t>(std::llround(tow_s * 1000.0)); }

// The data rows of a CSV file (header skipped); errors name the file.
Result<std::vector<std::vector<std::string>>> ReadRows(const std::string& path, size_t min_fields) {
  auto reader = LineReader::Open(path);
  if (!reader.ok()) return reader.status();
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (reader.value()->Next(&line)) {
    if (reader.value()->line_number() == 1 || line.empty()) continue;
    std::vector<std::string> f = SplitFields(line, ',');
    if (f.size() < min_fields) {
      return Result<std::vector<std::vector<std::string>>>::Error(
          reader.value()->Where("expected at least " + std::to_string(min_fields) + " fields"));
    }
    rows.push_back(std::move(f));
  }
  if (!reader.value()->error().empty()) return Result<std::vector<std::vector<std::string>>>::Error(reader.value()->error());
  return rows;
}

// A vehicle of sim/objects.csv in one scan.
struct TruthVehicle {
  int id = 0;
  std::string kind;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  // LiDAR frame
  double yaw_rad = 0.0, length_m = 0.0, width_m = 0.0;
  int visible_points = 0;
  double distance_m = 0.0;
  bool moving = false;
  double occluded_fraction = 0.0;
  bool end_on = false;
  double visible_length_m = std::numeric_limits<double>::quiet_NaN();  // NaN: not in the file (older logs); 0: no points
  double visible_top_m = std::numeric_limits<double>::quiet_NaN();
  // True when p (LiDAR frame) is inside the footprint grown by margin_m.
  bool Contains(const Eigen::Vector2d& p, double margin_m) const {
    const Eigen::Vector2d d = p - center;
    const double a = std::cos(yaw_rad) * d.x() + std::sin(yaw_rad) * d.y();
    const double l = -std::sin(yaw_rad) * d.x() + std::cos(yaw_rad) * d.y();
    return std::abs(a) <= 0.5 * length_m + margin_m && std::abs(l) <= 0.5 * width_m + margin_m;
  }
  // Azimuth distance from az_deg (ENU, clockwise from north) to the span of
  // the footprint seen from the sensor with the rig heading heading_deg; 0 inside.
  double AzimuthDistanceDeg(double az_deg, double heading_deg) const {
    const auto azimuth = [&](const Eigen::Vector2d& p) { return heading_deg - std::atan2(p.y(), p.x()) * kRadToDeg; };
    const double centre = azimuth(center);
    double lo = 0.0, hi = 0.0;
    const Eigen::Vector2d u(std::cos(yaw_rad), std::sin(yaw_rad)), v(-u.y(), u.x());
    for (int i : {-1, 1}) {
      for (int j : {-1, 1}) {
        const double rel = WrapDeg(azimuth(center + 0.5 * i * length_m * u + 0.5 * j * width_m * v) - centre);
        lo = std::min(lo, rel);
        hi = std::max(hi, rel);
      }
    }
    const double s = WrapDeg(az_deg - centre);
    return s >= lo && s <= hi ? 0.0 : std::min(std::abs(s - lo), std::abs(s - hi));
  }
};

struct ScanTruth {
  double tow_s = 0.0;
  std::vector<TruthVehicle> vehicles;
};

Result<std::map<std::string, ScanTruth>> ReadObjects(const std::string& path) {
  using R = Result<std::map<std::string, ScanTruth>>;
  auto rows = ReadRows(path, 17);
  if (!rows.ok()) return rows.status();
  std::map<std::string, ScanTruth> out;
  for (const auto& f : rows.value()) {
    TruthVehicle v;
    char* end = nullptr;
    v.id = std::atoi(f[3].c_str());
    v.kind = f[4];
    v.center = Eigen::Vector2d(std::strtod(f[5].c_str(), &end), std::strtod(f[6].c_str(), &end));
    v.yaw_rad = std::strtod(f[8].c_str(), &end);
    v.length_m = std::strtod(f[9].c_str(), &end);
    v.width_m = std::strtod(f[10].c_str(), &end);
    v.visible_points = std::atoi(f[12].c_str());
    v.distance_m = std::strtod(f[13].c_str(), &end);
    v.moving = f[14] == "1";
    v.occluded_fraction = std::strtod(f[15].c_str(), &end);
    v.end_on = f[16] == "1";
    if (f.size() >= 19) {  // empty: no point on it, nothing seen
      v.visible_length_m = f[17].empty() ? 0.0 : std::strtod(f[17].c_str(), &end);
      v.visible_top_m = f[18].empty() ? 0.0 : std::strtod(f[18].c_str(), &end);
    }
    if (!v.center.allFinite() || !(v.length_m > 0.0)) return R::Error(path + ": bad row for scan " + f[0]);
    ScanTruth& s = out[f[0]];
    s.tow_s = std::strtod(f[2].c_str(), &end);
    s.vehicles.push_back(v);
  }
  return out;
}

std::string FileName(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

const char* RigName(const sim::ScenarioOptions& s) {
  return !s.rig_car ? "tripod" : (s.rig_speed_mps > 0.0 ? "moving_car" : "parked_car");
}

// The categories of a bus at one instant (names in the order of the table).
const char* const kCategories[] = {"all",          "bus < 3 m",     "bus 3-8 m",      "bus >= 8 m",
                                   "bus static",   "bus moving",    "rig static",     "rig moving",
                                   "occluded",     "not occluded",  "end-on",         "side-on",
                                   "LiDAR tripod", "LiDAR car roof", "LiDAR bumper",  "bus visible",
                                   "bus hidden",   "no bus in range", "C/N0 fade < 2.5 dB", "C/N0 fade >= 2.5 dB",
                                   "seen as a truck", "seen beyond a truck"};
constexpr int kMountCategory = 12;   // + Mount
constexpr int kVisibleCategory = 15;  // visible, then hidden
constexpr int kNoBusCategory = 17;
constexpr int kFadeCategory = 18;     // the scene's receiver: C/N0 fading below 2.5 dB-Hz, then from it
constexpr double kFadeSplit_dbhz = 2.5;
constexpr int kTruckCategory = 20;   // seen as a truck, then beyond one (MonteCarloOptions::truck_length_m)

// Where the scene's LiDAR is (a car's LiDAR below the roof is on its front
// bumper, and the car's body hides what is behind it).
enum Mount { kTripod = 0, kCarRoof = 1, kCarBumper = 2 };
Mount MountOf(const sim::ScenarioOptions& s) {
  if (!s.rig_car) return kTripod;
  return s.lidar_mount_x_m > 0.0 ? kCarBumper : kCarRoof;
}

// A bus is "visible" in a scan with at least min_visible_points returns on
// it (the buses whose detection is scored), else "hidden".
// A bus is "seen as a truck" when the part of it its points cover is within a
// box truck's size (MonteCarloOptions::truck_length_m, truck_top_m), a bus
// with no point on it too; neither of the two in a log that predates the columns.
std::vector<int> CategoriesOf(const TruthVehicle& bus, bool rig_moving, Mount mount, const MonteCarloOptions& o) {
  std::vector<int> cats = {0,
                           bus.distance_m < 3.0 ? 1 : (bus.distance_m < 8.0 ? 2 : 3),
                           bus.moving ? 5 : 4,
                           rig_moving ? 7 : 6,
                           bus.occluded_fraction >= o.occluded_min_fraction ? 8 : 9,
                           bus.end_on ? 10 : 11,
                           kMountCategory + mount,
                           bus.visible_points >= o.min_visible_points ? kVisibleCategory : kVisibleCategory + 1};
  if (!std::isnan(bus.visible_length_m) && !std::isnan(bus.visible_top_m)) {
    const bool truck = bus.visible_length_m <= o.truck_length_m && bus.visible_top_m <= o.truck_top_m;
    cats.push_back(truck ? kTruckCategory : kTruckCategory + 1);
  }
  return cats;
}

}  // namespace

Proportion MonteCarloSummary::SignalPrecision() const {
  int nlos = nlos_true_positive;
  for (const auto& [state, n] : false_marks_by_signal) nlos += state.rfind("nlos_", 0) == 0 ? n : 0;
  return {nlos, nlos_marked};
}

namespace {

nlohmann::ordered_json JsonProportion(const Proportion& p) {
  return {{"successes", p.successes}, {"trials", p.trials}, {"rate", p.rate()}, {"low", p.low()}, {"high", p.high()}};
}

std::string Cell(const Proportion& p) {
  if (p.trials == 0) return "n/a";
  return Fmt("%.3f [%.3f, %.3f]", p.rate(), p.low(), p.high());
}

}  // namespace

double Proportion::low() const {
  if (trials == 0) return 0.0;
  const double n = trials, p = rate(), z2 = kZ95 * kZ95;
  return std::max(0.0, (p + z2 / (2 * n) - kZ95 * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n))) / (1 + z2 / n));
}

double Proportion::high() const {
  if (trials == 0) return 1.0;
  const double n = trials, p = rate(), z2 = kZ95 * kZ95;
  return std::min(1.0, (p + z2 / (2 * n) + kZ95 * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n))) / (1 + z2 / n));
}

std::string MonteCarloOptions::Validate() const {
  if (scenario.empty()) return "montecarlo: no scenario (the family's flag file) given";
  if (out_dir.empty()) return "montecarlo: no output directory given";
  if (last_seed < first_seed) return "montecarlo: the seed range is empty";
  if (nlos_method != "paper" && nlos_method != "geometric") {
    return "montecarlo: unknown NLOS method '" + nlos_method + "' (paper, geometric)";
  }
  bool ne = false;
  for (const std::string& m : modes) ne = ne || (m.size() > 3 && m.compare(m.size() - 3, 3, "_ne") == 0);
  if (!ne) return "montecarlo: the modes need one that uses the NLOS marks (wls_esf_ne, fgo_ne or window_ne)";
  if (min_visible_points < 1) return "montecarlo: min_visible_points must be >= 1";
  if (!(truck_length_m > 0.0) || !(truck_top_m > 0.0)) return "montecarlo: truck_length_m and truck_top_m must be > 0";
  if (!(occluded_min_fraction > 0.0 && occluded_min_fraction <= 1.0)) {
    return "montecarlo: occluded_min_fraction must be in (0, 1]";
  }
  if (!(match_distance_m > 0.0) || !(match_margin_m >= 0.0)) return "montecarlo: match distances must be positive";
  if (distance_bins_m.size() < 2 || !std::is_sorted(distance_bins_m.begin(), distance_bins_m.end())) {
    return "montecarlo: distance_bins_m needs at least two ascending edges";
  }
  return solve.lidar.Validate();
}

Status ParseSeedRange(const std::string& text, uint64_t* first, uint64_t* last) {
  const size_t dash = text.find('-');
  const std::string a = text.substr(0, dash), b = dash == std::string::npos ? a : text.substr(dash + 1);
  char* end_a = nullptr;
  char* end_b = nullptr;
  const unsigned long long x = std::strtoull(a.c_str(), &end_a, 10), y = std::strtoull(b.c_str(), &end_b, 10);
  if (a.empty() || b.empty() || *end_a != '\0' || *end_b != '\0' || a[0] == '-' || b[0] == '+' || y < x) {
    return Status::Error("--seeds=" + text + ": expected a seed range FIRST-LAST (e.g. 1-200) or one seed");
  }
  *first = x;
  *last = y;
  return Status::Ok();
}

namespace {

// One scene: draw, simulate (or reuse), solve with the LiDAR marks, score.
class SceneRun {
 public:
  SceneRun(const MonteCarloOptions& options, MonteCarloSummary* summary)
      : o_(options), sum_(summary), mode_sum_(options.modes.size(), 0.0), mode_sq_(options.modes.size(), 0.0) {}

  Result<SceneResult> Run(const sim::ScenarioOptions& family, uint64_t seed) {
    SceneResult r;
    r.seed = seed;
    sim::ScenarioOptions seeded = family;
    seeded.seed = seed;
    auto drawn = sim::DrawScenario(seeded);
    if (!drawn.ok()) return drawn.status();
    const sim::ScenarioOptions& s = drawn.value();
    r.name = s.name;
    r.rig = RigName(s);
    r.lidar_height_m = s.lidar_height_m;
    mount_ = MountOf(s);
    fade_category_ = s.cn0_fade_sigma_dbhz < kFadeSplit_dbhz ? kFadeCategory : kFadeCategory + 1;
    r.rig_speed_mps = s.rig_speed_mps;
    for (const sim::VehicleSpec& v : s.vehicles) r.buses += v.type == sim::VehicleType::kBus;
    const std::string dir = o_.out_dir + Fmt("/scenes/seed_%04llu", static_cast<unsigned long long>(seed));
    const std::string log_dir = dir + "/log";

    // 1. The log: simulated, or reused when drawn from the same flags and its scans are there.
    auto t0 = Clock::now();
    const std::string expected = "# effective settings of the simulation\n" + s.ToFlags();
    r.reused_log = o_.reuse_logs && ReadWholeFile(log_dir + "/sim/scenario.flags") == expected && ScansPresent(log_dir);
    if (!r.reused_log) {
      auto report = sim::SimulateLog(s, log_dir);
      if (!report.ok()) return report.status();
    }
    r.simulate_s = Seconds(t0, Clock::now());
    auto paths = LocateLog(log_dir);
    if (!paths.ok()) return paths.status();

    // 2. The solve run with NLOS marks from the log's LiDAR, scored against blocked.csv.
    t0 = Clock::now();
    SolveConfig c = o_.solve;
    c.obs_path = paths->obs;
    c.nav_paths = paths->nav;
    c.log_dir = log_dir;
    c.modes = o_.modes;
    c.measurement.systems.fill(false);
    for (const std::string& sys : SplitList(s.systems, ',')) {
      c.measurement.systems[static_cast<int>(*SystemFromLetter(sys[0]))] = true;
    }
    c.nlos_method = o_.nlos_method;
    auto truth = Truth::ReadCsv(paths->truth);
    if (!truth.ok()) return truth.status();
    c.truth = std::make_shared<Truth>(std::move(truth.value()));
    c.out_dir = dir + "/solve";
    c.progress.mode = ProgressMode::kOff;
    c.settings = {"program   : skygraph_experiment (Monte-Carlo)", "scene     : " + s.name};
    if (!MakeDirs(c.out_dir)) return Status::Error(c.out_dir + ": cannot create the directory");
    auto solved = RunSolve(c);
    if (!solved.ok()) return solved.status();
    r.solve_s = Seconds(t0, Clock::now());
    r.blocked = solved->nlos.blocked;
    r.marked = solved->nlos.marked;
    r.true_positive = solved->nlos.true_positive;
    sum_->nlos_blocked += solved->nlos.blocked;
    sum_->nlos_marked += solved->nlos.marked;
    sum_->nlos_true_positive += solved->nlos.true_positive;
    sum_->nlos_epochs += solved->nlos.epochs;
    sum_->lidar_epochs += solved->lidar_epochs;
    for (size_t k = 0; k < o_.modes.size() && k < solved->modes.size(); ++k) {
      const ModeSummary& m = solved->modes[k];
      r.mode_mean_3d_m.push_back(m.truth_solved > 0 ? m.error_3d_m.mean : std::nan(""));
      if (m.truth_solved > 0) {
        mode_sum_[k] += m.error_3d_m.mean * m.truth_solved;
        mode_sq_[k] += m.error_3d_m.rms * m.error_3d_m.rms * m.truth_solved;
        sum_->mode_epochs[k] += m.truth_solved;
      }
    }

    // 3. The truth, and the score per category and per scan.
    t0 = Clock::now();
    auto objects = ReadObjects(log_dir + "/sim/objects.csv");
    if (!objects.ok()) return objects.status();
    for (auto& [file, truth_scan] : objects.value()) by_time_.emplace(TowKey(truth_scan.tow_s), &truth_scan);
    const sim::Scene scene(s);
    const GpsTime start(s.start_gps_week, s.start_gps_tow_s);
    Status st = ScoreNlos(log_dir, c.out_dir + "/nlos.csv", scene, s.start_gps_tow_s);
    if (!st.ok()) return st;
    auto marker = LidarNlosMarker::Open(paths.value(), [&] {
      LidarNlosOptions lo = o_.solve.lidar;
      lo.method = o_.nlos_method;
      return lo;
    }());
    if (!marker.ok()) return marker.status();
    const std::vector<LidarScanEntry>& scans = marker.value()->scans();
    auto misses = OutputFile::Open(dir + "/misses.csv");
    if (!misses.ok()) return misses.status();
    std::fprintf(misses.value()->get(), "%s\n", kMissesHeader);
    for (size_t i = 0; i < scans.size(); ++i) {
      auto det = marker.value()->Detections(i);
      if (!det.ok()) return det.status();
      const std::string scan_name = FileName(scans[i].path);
      const auto it = objects->find(scan_name);
      const std::vector<TruthVehicle> none;
      const bool rig_moving = scene.Rig(scans[i].time - start).speed_mps > kMovingSpeed_mps;
      ScoreDetections(*det.value(), it == objects->end() ? none : it->second.vehicles, rig_moving, scan_name,
                      it == objects->end() ? 0.0 : it->second.tow_s, misses.value()->get(), &r);
      ++r.scans;
    }
    if (Status closed = misses.value()->Close(); !closed.ok()) return closed;
    st = ScoreEpochBuses(c.out_dir, objects.value(), scene, start, &r);
    if (!st.ok()) return st;
    detected_at_.clear();
    r.detect_s = Seconds(t0, Clock::now());
    sum_->scans += r.scans;
    sum_->false_buses += r.false_buses;
    if (!o_.keep_scans) RemoveScans(scans);
    return r;
  }

  // The pooled errors of the modes, after the last scene.
  void Finish() {
    for (size_t k = 0; k < sum_->modes.size(); ++k) {
      const int n = sum_->mode_epochs[k];
      sum_->mode_mean_3d_m.push_back(n > 0 ? mode_sum_[k] / n : std::nan(""));
      sum_->mode_rms_3d_m.push_back(n > 0 ? std::sqrt(mode_sq_[k] / n) : std::nan(""));
    }
  }

 private:
  static bool ScansPresent(const std::string& log_dir) {
    auto index = ReadLidarIndex(log_dir + "/lidar/index.csv");
    if (!index.ok()) return false;
    for (const LidarScanEntry& e : index.value()) {
      if (!IsFile(e.path)) return false;
    }
    return true;
  }

  void RemoveScans(const std::vector<LidarScanEntry>& scans) {
    for (const LidarScanEntry& e : scans) {
      if (std::remove(e.path.c_str()) != 0) ++sum_->scans_not_removed;
    }
  }

  // The truth of the scan nearest to tow_s (within kScanMatch_s), or null.
  const ScanTruth* TruthAt(double tow_s) const {
    const int64_t key = TowKey(tow_s);
    const ScanTruth* best = nullptr;
    int64_t best_d = static_cast<int64_t>(kScanMatch_s * 1000.0) + 1;
    auto it = by_time_.lower_bound(key);
    for (int step = 0; step < 2; ++step) {
      if (it != by_time_.end() && std::llabs(it->first - key) < best_d) {
        best_d = std::llabs(it->first - key);
        best = it->second;
      }
      if (it == by_time_.begin()) break;
      --it;
    }
    return best;
  }

  // Every satellite-epoch that is marked NLOS or blocked, to the category of its bus.
  Status ScoreNlos(const std::string& log_dir, const std::string& nlos_csv, const sim::Scene& scene, double start_tow_s) {
    auto signals = ReadRows(log_dir + "/sim/signals.csv", 13);
    if (!signals.ok()) return signals.status();
    auto blocked = ReadRows(log_dir + "/blocked.csv", 3);
    if (!blocked.ok()) return blocked.status();
    auto marks = ReadRows(nlos_csv, 4);
    if (!marks.ok()) return marks.status();
    auto poses = ReadRows(log_dir + "/pose.csv", 5);
    if (!poses.ok()) return poses.status();
    struct Signal {
      double azimuth_deg = 0.0;
      int bus = -1;  // the blocking bus, -1 when no bus blocks it
      std::string state;  // los, los_multipath, nlos_building, ...
    };
    std::map<std::pair<int64_t, std::string>, Signal> signal;
    for (const auto& f : signals.value()) {
      Signal sig;
      sig.azimuth_deg = std::atof(f[3].c_str());
      sig.state = f[5];
      if (f[6] == "bus" && !f[12].empty()) sig.bus = std::atoi(f[12].c_str());
      signal[{TowKey(std::atof(f[1].c_str())), f[2]}] = sig;
    }
    std::map<int64_t, double> heading;
    for (const auto& f : poses.value()) heading[TowKey(std::atof(f[1].c_str()))] = std::atof(f[4].c_str());
    std::set<std::pair<int64_t, std::string>> is_blocked, is_marked;
    std::map<std::pair<int64_t, std::string>, std::string> reason;  // the marker's, of every row of nlos.csv
    for (const auto& f : blocked.value()) is_blocked.insert({TowKey(std::atof(f[1].c_str())), f[2]});
    for (const auto& f : marks.value()) {
      const std::pair<int64_t, std::string> key{TowKey(std::atof(f[1].c_str())), f[2]};
      if (f[3] == "nlos") is_marked.insert(key);
      if (f.size() > 4) reason[key] = f[4];
    }
    std::set<std::pair<int64_t, std::string>> all = is_blocked;
    all.insert(is_marked.begin(), is_marked.end());
    for (const auto& key : all) {
      const bool b = is_blocked.count(key) > 0, m = is_marked.count(key) > 0;
      const double tow = key.first / 1000.0;
      const ScanTruth* truth = TruthAt(tow);
      const auto sig = signal.find(key);
      const TruthVehicle* bus = nullptr;
      if (truth != nullptr && sig != signal.end()) {
        if (sig->second.bus >= 0) {
          for (const TruthVehicle& v : truth->vehicles) {
            if (v.id == sig->second.bus) bus = &v;
          }
        } else if (heading.count(key.first)) {
          double best = 1e9;  // marked, not blocked by a bus: the bus nearest in azimuth
          for (const TruthVehicle& v : truth->vehicles) {
            if (v.kind != "bus") continue;
            const double d = v.AzimuthDistanceDeg(sig->second.azimuth_deg, heading[key.first]);
            if (d < best) best = d, bus = &v;
          }
        }
      }
      if (m && !b) {
        const std::string state = sig != signal.end() ? sig->second.state : "not in signals.csv";
        ++sum_->false_marks_by_signal[state];
        const auto r = reason.find(key);
        ++sum_->false_marks_by_reason[(r == reason.end() ? std::string("no row in nlos.csv") : ReasonKey(r->second)) +
                                      " [" + state + "]"];
      }
      if (b && !m) {
        const auto r = reason.find(key);
        const char* seen = bus == nullptr ? "its bus not in objects.csv"
                           : bus->visible_points >= o_.min_visible_points ? "bus visible" : "bus hidden";
        ++sum_->missed_by_reason[(r == reason.end() ? std::string("no row in nlos.csv (epoch not marked)")
                                                    : ReasonKey(r->second)) + " [" + seen + "]"];
      }
      std::vector<int> cats = {0};
      if (bus != nullptr) {
        const bool rig_moving = scene.Rig(tow - start_tow_s).speed_mps > kMovingSpeed_mps;
        cats = CategoriesOf(*bus, rig_moving, mount_, o_);
      } else if (!b) {
        cats.push_back(kNoBusCategory);
      } else {
        ++sum_->blocked_unattributed;  // a blocked satellite whose bus is not in objects.csv
      }
      cats.push_back(fade_category_);  // a scene-wide category: every satellite-epoch of the scene
      for (int cat : cats) {
        NlosCategory& c = sum_->categories[cat];
        c.true_positive += b && m;
        c.false_positive += m && !b;
        c.false_negative += b && !m;
      }
    }
    by_time_.clear();
    return Status::Ok();
  }

  // The buses the NLOS decision held at each served epoch (solve/skyplot.csv
  // gives the epochs and their scans, solve/epoch_buses.csv the boxes) against
  // the truth of the epoch's scan.
  Status ScoreEpochBuses(const std::string& solve_dir, const std::map<std::string, ScanTruth>& objects,
                         const sim::Scene& scene, const GpsTime& start, SceneResult* r) {
    auto sky = ReadRows(solve_dir + "/skyplot.csv", 3);
    if (!sky.ok()) return sky.status();
    auto rows = ReadRows(solve_dir + "/epoch_buses.csv", 12);
    if (!rows.ok()) return rows.status();
    std::map<int64_t, std::string> served;  // epoch -> its scan
    for (const auto& f : sky.value()) served.emplace(TowKey(std::strtod(f[1].c_str(), nullptr)), f[2]);
    struct Held {
      Eigen::Vector2d centre;  // LiDAR frame of the epoch's scan
      double distance_m;       // from the sensor to its footprint
    };
    std::map<int64_t, std::vector<Held>> held;  // epoch -> its buses
    for (const auto& f : rows.value()) {
      if (f[3] == "possible") continue;
      const auto field = [&](int k) { return std::strtod(f[k].c_str(), nullptr); };  // kEpochBusesCsvHeader
      const Eigen::Vector2d c(field(5), field(6));
      const double yaw = field(8), length = field(9), width = field(10);
      if (!c.allFinite() || !std::isfinite(yaw) || !std::isfinite(length) || !std::isfinite(width)) {
        return Status::Error(solve_dir + "/epoch_buses.csv: a non-finite box at " + f[1]);
      }
      // The sensor (the origin) in the box's axes: its distance to the footprint.
      const double along = std::abs(std::cos(yaw) * c.x() + std::sin(yaw) * c.y());
      const double across = std::abs(-std::sin(yaw) * c.x() + std::cos(yaw) * c.y());
      held[TowKey(field(1))].push_back(
          Held{c, std::hypot(std::max(0.0, along - 0.5 * length), std::max(0.0, across - 0.5 * width))});
    }
    const std::vector<TruthVehicle> none;
    for (const auto& [key, scan] : served) {
      ++sum_->served_epochs;
      const auto it = objects.find(scan);
      const std::vector<TruthVehicle>& truth = it == objects.end() ? none : it->second.vehicles;
      const auto h = held.find(key);
      const std::vector<Held> empty;
      const std::vector<Held>& boxes = h == held.end() ? empty : h->second;
      const auto on = [&](const Held& b, const TruthVehicle& v) {
        return (b.centre - v.center).norm() < o_.match_distance_m || v.Contains(b.centre, o_.match_margin_m);
      };
      for (const Held& b : boxes) {
        bool real = false;
        for (const TruthVehicle& v : truth) real = real || (v.kind == "bus" && on(b, v));
        const bool near = b.distance_m < 8.0;
        ++sum_->epoch_buses;
        sum_->epoch_buses_within_8m += near;
        sum_->epoch_false_buses += !real;
        sum_->epoch_false_buses_within_8m += !real && near;
      }
      const double tow = key / 1000.0;
      const bool rig_moving = scene.Rig(tow - start.tow_s()).speed_mps > kMovingSpeed_mps;  // as ScoreNlos
      for (const TruthVehicle& v : truth) {
        if (v.kind != "bus" || !(v.distance_m < 8.0)) continue;
        bool found = false;
        for (const Held& b : boxes) found = found || on(b, v);
        if (v.visible_points < o_.min_visible_points) {
          sum_->epoch_hidden_within_8m.successes += found;
          ++sum_->epoch_hidden_within_8m.trials;
          continue;
        }
        ++r->epoch_bus_checks;
        r->epoch_bus_held += found;
        if (!found) ++sum_->epoch_missed_by_history[DetectionHistory(v.id, tow) + " [" + kCategories[kMountCategory + mount_] + "]"];
        sum_->epoch_within_8m.successes += found;
        ++sum_->epoch_within_8m.trials;
        for (int cat : CategoriesOf(v, rig_moving, mount_, o_)) {
          if (cat >= 1 && cat <= 3) continue;  // distance
          sum_->epoch_by_category[cat].detected.successes += found;
          ++sum_->epoch_by_category[cat].detected.trials;
        }
      }
    }
    return Status::Ok();
  }

  // When the scans of the scene detected bus `id` as a bus, seen from epoch tow_s.
  std::string DetectionHistory(int id, double tow_s) const {
    const auto it = detected_at_.find(id);
    if (it == detected_at_.end() || it->second.empty()) return "never detected as a bus in the scene";
    bool before = false, after = false;
    double first_after = 1e300;
    for (double t : it->second) {
      before = before || t < tow_s;
      if (t > tow_s) after = true, first_after = std::min(first_after, t);
    }
    if (before && after) return "detected before and after the epoch";
    if (before) return "detected only before the epoch";
    return first_after - tow_s > o_.solve.lidar.track_lag_s ? "detected only later than the lag after the epoch"
                                                            : "detected only within the lag after the epoch";
  }

  bool Matches(const perception::Detection& d, const TruthVehicle& v) const {
    return (d.extended.center_m.head<2>() - v.center).norm() < o_.match_distance_m ||
           v.Contains(d.box.center_m.head<2>(), o_.match_margin_m);
  }

  // The detection that holds most of a missed bus: the largest cluster or
  // joined face (not a part of one) whose measured centre is in its
  // footprint grown by match_margin_m; null when there is none.
  const perception::Detection* LargestOn(const perception::DetectionResult& det, const TruthVehicle& v) const {
    const perception::Detection* best = nullptr;
    for (const perception::Detection& d : det.detections) {
      if (d.why_not_bus.rfind("part of face", 0) == 0 || !v.Contains(d.box.center_m.head<2>(), o_.match_margin_m)) continue;
      if (best == nullptr || d.points > best->points) best = &d;
    }
    return best;
  }

  // One row of misses.csv (kMissesHeader).
  static void WriteMiss(std::FILE* f, const std::string& scan, const char* what, const TruthVehicle* v,
                        const perception::Detection* d, const std::string& reason) {
    std::fprintf(f, "%s,%s,", scan.c_str(), what);
    if (v != nullptr) {
      std::fprintf(f, "%d,%.2f,%d,%d,%.3f,%d,", v->id, v->distance_m, v->visible_points, v->moving ? 1 : 0,
                   v->occluded_fraction, v->end_on ? 1 : 0);
    } else {
      std::fprintf(f, ",,,,,,");
    }
    if (d != nullptr) {
      std::fprintf(f, "%d,%.3f,%.3f,%.2f,%.2f,%.2f,%.2f,%s,", d->points, d->box.center_m.x(), d->box.center_m.y(),
                   d->box.length_m, d->box.width_m, d->box.height_m, d->box.TopZ() - d->ground_z_m,
                   UnquotedField(d->view.Describe()).c_str());
    } else {
      std::fprintf(f, ",,,,,,,,");
    }
    std::fprintf(f, "%s\n", UnquotedField(reason).c_str());
  }

  void ScoreDetections(const perception::DetectionResult& det, const std::vector<TruthVehicle>& truth, bool rig_moving,
                       const std::string& scan, double tow_s, std::FILE* misses, SceneResult* r) {
    for (const TruthVehicle& v : truth) {
      if (v.kind != "bus" || v.visible_points < o_.min_visible_points) continue;
      bool found = false;
      for (const perception::Detection& d : det.detections) found = found || (d.bus && Matches(d, v));
      if (found) detected_at_[v.id].push_back(tow_s);
      ++r->bus_scans;
      r->bus_scans_detected += found;
      if (!found) {
        const perception::Detection* d = LargestOn(det, v);
        const std::string reason = d == nullptr ? "no cluster on the bus"
                                   : d->bus     ? "a bus, off the true one"
                                                : d->why_not_bus.empty() ? "not analysed" : d->why_not_bus;
        WriteMiss(misses, scan, "missed", &v, d, reason);
        if (v.distance_m < 8.0) ++sum_->miss_reasons[ReasonKey(reason)];
      }
      for (size_t k = 0; k + 1 < o_.distance_bins_m.size(); ++k) {
        if (v.distance_m >= o_.distance_bins_m[k] && v.distance_m < o_.distance_bins_m[k + 1]) {
          sum_->by_distance[k].detected.successes += found;
          ++sum_->by_distance[k].detected.trials;
        }
      }
      if (v.distance_m < 8.0) {
        sum_->within_8m.successes += found;
        ++sum_->within_8m.trials;
        for (int cat : CategoriesOf(v, rig_moving, mount_, o_)) {
          if (cat >= 1 && cat <= 3) continue;  // distance: the bins
          sum_->by_category[cat].detected.successes += found;
          ++sum_->by_category[cat].detected.trials;
        }
      }
    }
    for (const perception::Detection& d : det.detections) {
      if (!d.bus) continue;
      bool real = false;
      for (const TruthVehicle& v : truth) real = real || (v.kind == "bus" && Matches(d, v));
      r->false_buses += !real;
      if (!real) {
        WriteMiss(misses, scan, "false_bus", nullptr, &d, perception::BusEvidenceName(d.evidence));
        ++sum_->false_bus_evidence[perception::BusEvidenceName(d.evidence)];
      }
    }
  }

  const MonteCarloOptions& o_;
  MonteCarloSummary* sum_;
  std::map<int64_t, const ScanTruth*> by_time_;
  std::map<int, std::vector<double>> detected_at_;  // bus id -> the times of the scans that detected it (this scene)
  Mount mount_ = kTripod;  // of the scene being scored
  int fade_category_ = kFadeCategory;  // ... and its receiver's C/N0 fading
  std::vector<double> mode_sum_, mode_sq_;
};

}  // namespace

Result<MonteCarloSummary> RunMonteCarlo(const MonteCarloOptions& options, std::FILE* log) {
  using R = Result<MonteCarloSummary>;
  const auto t_start = Clock::now();
  const std::string invalid = options.Validate();
  if (!invalid.empty()) return R::Error(invalid);
  auto family = sim::ReadScenarioFile(options.scenario);
  if (!family.ok()) return family.status();
  sim::ScenarioOptions base = family.value();
  for (const std::string& item : options.set) {
    const Status st = sim::ApplyScenarioFlag(item, "--set: ", 0, &base);
    if (!st.ok()) return st;
  }
  if (!base.family.enabled) return R::Error(options.scenario + ": not a scene family (no --family=random_street)");
  if (!base.lidar) return R::Error(options.scenario + ": the family writes no LiDAR scans (--lidar=false)");
  if (!MakeDirs(options.out_dir + "/scenes")) return R::Error(options.out_dir + "/scenes: cannot create the directory");

  MonteCarloSummary sum;
  for (const char* name : kCategories) sum.categories.push_back(NlosCategory{name, 0, 0, 0});
  for (size_t k = 0; k + 1 < options.distance_bins_m.size(); ++k) {
    sum.by_distance.push_back(DetectionBin{Fmt("%g-%g m", options.distance_bins_m[k], options.distance_bins_m[k + 1]), {}});
  }
  for (const char* name : kCategories) sum.by_category.push_back(DetectionBin{name, {}});
  sum.epoch_by_category = sum.by_category;
  sum.modes = options.modes;
  sum.mode_epochs.assign(options.modes.size(), 0);
  SceneRun run(options, &sum);
  ProgressBar bar("scenes", "scenes", options.progress);
  const int64_t scenes = static_cast<int64_t>(options.last_seed - options.first_seed + 1);
  for (uint64_t seed = options.first_seed; seed <= options.last_seed; ++seed) {
    auto scene = run.Run(base, seed);
    if (!scene.ok()) return R::Error("seed " + std::to_string(seed) + ": " + scene.message());
    const SceneResult& r = scene.value();
    sum.simulate_s += r.simulate_s;
    sum.solve_s += r.solve_s;
    sum.detect_s += r.detect_s;
    if (log != nullptr) {
      bar.Clear();
      std::fprintf(log,
                   "seed %llu (%s, %s, LiDAR %.2f m, %d bus%s): NLOS %d/%d marked true, %d blocked; buses detected "
                   "in %d/%d scans, %d false; %s %.2f s, solve %.2f s, score %.2f s\n",
                   static_cast<unsigned long long>(seed), r.name.c_str(), r.rig.c_str(), r.lidar_height_m, r.buses,
                   r.buses == 1 ? "" : "es", r.true_positive, r.marked, r.blocked, r.bus_scans_detected, r.bus_scans,
                   r.false_buses, r.reused_log ? "log reused" : "simulate", r.simulate_s, r.solve_s, r.detect_s);
      std::fflush(log);
    }
    sum.scenes.push_back(r);
    bar.Update(static_cast<int64_t>(sum.scenes.size()), scenes);
  }
  bar.Finish();
  run.Finish();
  sum.total_s = Seconds(t_start, Clock::now());
  const Status st = WriteMonteCarloOutputs(options, sum);
  if (!st.ok()) return st;
  return sum;
}

std::string FormatMonteCarloTables(const MonteCarloOptions& o, const MonteCarloSummary& s) {
  std::string out;
  const Proportion precision{s.nlos_true_positive, s.nlos_marked}, recall{s.nlos_true_positive, s.nlos_blocked};
  out += Fmt("Monte-Carlo over %zu scenes of %s (seeds %llu-%llu), NLOS method %s\n", s.scenes.size(),
             o.scenario.c_str(), static_cast<unsigned long long>(o.first_seed),
             static_cast<unsigned long long>(o.last_seed), o.nlos_method.c_str());
  out += Fmt("NLOS marks vs blocked.csv: precision %s, recall %s (marked %d, blocked %d, true %d; %d epochs, %d "
             "served by a scan)\n\n",
             Cell(precision).c_str(), Cell(recall).c_str(), s.nlos_marked, s.nlos_blocked, s.nlos_true_positive,
             s.nlos_epochs, s.lidar_epochs);
  out += Fmt("%-16s %7s %7s %7s  %-22s  %-22s\n", "category", "true", "false+", "false-", "precision [95% Wilson]",
             "recall [95% Wilson]");
  for (const NlosCategory& c : s.categories) {
    out += Fmt("%-16s %7d %7d %7d  %-22s  %-22s\n", c.name.c_str(), c.true_positive, c.false_positive, c.false_negative,
               Cell(c.precision()).c_str(), Cell(c.recall()).c_str());
  }
  if (s.blocked_unattributed > 0) {
    out += Fmt("(%d blocked satellite-epochs whose bus has no row in objects.csv: in \"all\" only)\n",
               s.blocked_unattributed);
  }
  if (!s.false_marks_by_signal.empty()) {
    out += "false marks by the signal's truth (sim/signals.csv state):";
    for (const auto& [state, n] : s.false_marks_by_signal) out += Fmt(" %s %d", state.c_str(), n);
    out += "\n";
    out += "marks on NLOS signals (a bus, a building or a vehicle blocks them; the fix's precision, not the "
           "bus's): " + Cell(s.SignalPrecision()) + "\n";
  }
  if (!s.false_marks_by_reason.empty()) {
    out += "false marks (marked, not blocked) by the marker's reason (solve/nlos.csv, numbers as N) [the signal's "
           "truth]:\n";
    for (const auto& [n, reason] : ByCount(s.false_marks_by_reason)) out += Fmt("  %6d  %s\n", n, reason.c_str());
  }
  if (!s.missed_by_reason.empty()) {
    out += "missed (blocked, not marked) by the marker's reason (solve/nlos.csv, numbers as N) [the bus in the "
           "epoch's scan]:\n";
    for (const auto& [n, reason] : ByCount(s.missed_by_reason)) out += Fmt("  %6d  %s\n", n, reason.c_str());
  }
  out += Fmt("\nBus detection per scan (buses with >= %d visible points; detected: a bus detection on it)\n",
             o.min_visible_points);
  out += Fmt("%-16s %7s %7s  %-22s\n", "distance", "buses", "found", "rate [95% Wilson]");
  for (const DetectionBin& b : s.by_distance) {
    out += Fmt("%-16s %7d %7d  %-22s\n", b.name.c_str(), b.detected.trials, b.detected.successes,
               Cell(b.detected).c_str());
  }
  out += Fmt("%-16s %7d %7d  %-22s\n", "within 8 m", s.within_8m.trials, s.within_8m.successes,
             Cell(s.within_8m).c_str());
  out += "within 8 m by category:\n";
  for (const DetectionBin& b : s.by_category) {
    if (b.detected.trials == 0) continue;
    out += Fmt("%-16s %7d %7d  %-22s\n", b.name.c_str(), b.detected.trials, b.detected.successes,
               Cell(b.detected).c_str());
  }
  out += Fmt("false buses: %d in %d scans\n", s.false_buses, s.scans);
  out += Fmt("\nBus detection at the GNSS epochs as the NLOS decision holds them (tracked, backward and the scan's own "
             "buses of solve/epoch_buses.csv; %d epochs served)\n", s.served_epochs);
  out += Fmt("%-16s %7s %7s  %-22s\n", "within 8 m", "buses", "held", "rate [95% Wilson]");
  for (const DetectionBin& b : s.epoch_by_category) {
    if (b.detected.trials == 0) continue;
    out += Fmt("%-16s %7d %7d  %-22s\n", b.name.c_str(), b.detected.trials, b.detected.successes,
               Cell(b.detected).c_str());
  }
  out += Fmt("%-16s %7d %7d  %-22s  (fewer than %d visible points)\n", "hidden", s.epoch_hidden_within_8m.trials,
             s.epoch_hidden_within_8m.successes, Cell(s.epoch_hidden_within_8m).c_str(), o.min_visible_points);
  out += Fmt("held buses on no true bus: %d of %d (within 8 m of the sensor: %d of %d)\n", s.epoch_false_buses,
             s.epoch_buses, s.epoch_false_buses_within_8m, s.epoch_buses_within_8m);
  out += "buses within 8 m not held, by when the scene's scans detected them [the LiDAR]:\n";
  for (const auto& [n, why] : ByCount(s.epoch_missed_by_history)) out += Fmt("  %6d  %s\n", n, why.c_str());
  for (const auto& [evidence, n] : s.false_bus_evidence) out += Fmt("  %6d  %s\n", n, evidence.c_str());
  const std::vector<std::pair<int, std::string>> reasons = ByCount(s.miss_reasons);
  int missed = 0;
  for (const auto& [n, reason] : reasons) missed += n;
  out += Fmt("buses within 8 m missed: %d bus-scans, by the reason for the cluster on the bus (scenes/*/misses.csv)\n", missed);
  for (const auto& [n, reason] : reasons) out += Fmt("  %6d  %s\n", n, reason.c_str());
  out += "\n";
  for (size_t k = 0; k < s.modes.size(); ++k) {
    out += Fmt("%-12s mean 3D error %.2f m, RMS %.2f m over %d epochs\n", s.modes[k].c_str(), s.mode_mean_3d_m[k],
               s.mode_rms_3d_m[k], s.mode_epochs[k]);
  }
  const double n = std::max<size_t>(s.scenes.size(), 1);
  out += Fmt("time: %.1f s (simulate %.1f s, solve %.1f s, detect and score %.1f s; %.2f s a scene)\n", s.total_s,
             s.simulate_s, s.solve_s, s.detect_s, s.total_s / n);
  if (s.scans_not_removed > 0) out += Fmt("warning: %d scans could not be deleted\n", s.scans_not_removed);
  return out;
}

Status WriteMonteCarloOutputs(const MonteCarloOptions& o, const MonteCarloSummary& s) {
  // summary.json: the single log's "nlos" keys, then the tables.
  const Proportion precision{s.nlos_true_positive, s.nlos_marked}, recall{s.nlos_true_positive, s.nlos_blocked};
  nlohmann::ordered_json j = {
      {"scenario", o.scenario},
      {"seeds", std::to_string(o.first_seed) + "-" + std::to_string(o.last_seed)},
      {"scenes", s.scenes.size()},
      {"nlos_method", o.nlos_method},
      {"nlos",
       {{"precision", precision.rate()},
        {"recall", recall.rate()},
        {"marked", s.nlos_marked},
        {"blocked", s.nlos_blocked},
        {"true_positive", s.nlos_true_positive},
        {"epochs", s.nlos_epochs},
        {"lidar_epochs", s.lidar_epochs},
        {"precision_low", precision.low()},
        {"precision_high", precision.high()},
        {"recall_low", recall.low()},
        {"recall_high", recall.high()}}}};
  nlohmann::ordered_json& categories = j["nlos_categories"] = nlohmann::ordered_json::object();
  for (const NlosCategory& c : s.categories) {
    categories[c.name] = {{"true_positive", c.true_positive},
                          {"false_positive", c.false_positive},
                          {"false_negative", c.false_negative},
                          {"precision", JsonProportion(c.precision())},
                          {"recall", JsonProportion(c.recall())}};
  }
  j["nlos_blocked_unattributed"] = s.blocked_unattributed;
  j["nlos_false_marks_by_signal"] = s.false_marks_by_signal;
  j["nlos_signal_precision"] = JsonProportion(s.SignalPrecision());
  j["nlos_false_marks_by_reason"] = s.false_marks_by_reason;
  j["nlos_missed_by_reason"] = s.missed_by_reason;
  nlohmann::ordered_json detection = {{"min_visible_points", o.min_visible_points},
                                      {"scans", s.scans},
                                      {"false_buses", s.false_buses},
                                      {"within_8m", JsonProportion(s.within_8m)}};
  nlohmann::ordered_json& by_distance = detection["by_distance"] = nlohmann::ordered_json::array();
  for (size_t k = 0; k < s.by_distance.size(); ++k) {
    by_distance.push_back({{"min_m", o.distance_bins_m[k]},
                           {"max_m", o.distance_bins_m[k + 1]},
                           {"detected", JsonProportion(s.by_distance[k].detected)}});
  }
  nlohmann::ordered_json& by_category = detection["within_8m_by_category"] = nlohmann::ordered_json::object();
  for (const DetectionBin& b : s.by_category) {
    if (b.detected.trials > 0) by_category[b.name] = JsonProportion(b.detected);
  }
  detection["within_8m_missed_by_reason"] = s.miss_reasons;
  detection["false_buses_by_evidence"] = s.false_bus_evidence;
  j["detection"] = detection;
  nlohmann::ordered_json held = {{"served_epochs", s.served_epochs},
                                 {"within_8m", JsonProportion(s.epoch_within_8m)},
                                 {"hidden_within_8m", JsonProportion(s.epoch_hidden_within_8m)},
                                 {"held_buses", s.epoch_buses},
                                 {"held_false_buses", s.epoch_false_buses},
                                 {"held_buses_within_8m", s.epoch_buses_within_8m},
                                 {"held_false_buses_within_8m", s.epoch_false_buses_within_8m},
                                 {"within_8m_missed_by_history", s.epoch_missed_by_history}};
  nlohmann::ordered_json& held_by_category = held["within_8m_by_category"] = nlohmann::ordered_json::object();
  for (const DetectionBin& b : s.epoch_by_category) {
    if (b.detected.trials > 0) held_by_category[b.name] = JsonProportion(b.detected);
  }
  j["detection_at_epochs"] = held;
  nlohmann::ordered_json& modes = j["modes"] = nlohmann::ordered_json::object();
  for (size_t k = 0; k < s.modes.size(); ++k) {
    modes[s.modes[k]] = {{"truth_epochs", s.mode_epochs[k]},
                         {"mean_3d_m", s.mode_mean_3d_m[k]},
                         {"rms_3d_m", s.mode_rms_3d_m[k]}};
  }
  j["time_s"] = {{"simulate", s.simulate_s}, {"solve", s.solve_s}, {"detect", s.detect_s}, {"total", s.total_s}};
  Status st = WriteJsonFile(o.out_dir + "/summary.json", j);
  if (!st.ok()) return st;

  // montecarlo.csv: one row per scene.
  auto csv = OutputFile::Open(o.out_dir + "/montecarlo.csv");
  if (!csv.ok()) return csv.status();
  std::FILE* f = csv.value()->get();
  std::fputs("seed,name,rig,lidar_height_m,rig_speed_mps,buses,scans,bus_scans,bus_scans_detected,false_buses,blocked,"
             "marked,true_positive",
             f);
  for (const std::string& m : o.modes) std::fprintf(f, ",%s_mean_3d_m", m.c_str());
  std::fputs(",log_reused,simulate_s,solve_s,detect_s,epoch_bus_checks,epoch_bus_held\n", f);
  for (const SceneResult& r : s.scenes) {
    std::fprintf(f, "%llu,%s,%s,%.2f,%.2f,%d,%d,%d,%d,%d,%d,%d,%d", static_cast<unsigned long long>(r.seed),
                 r.name.c_str(), r.rig.c_str(), r.lidar_height_m, r.rig_speed_mps, r.buses, r.scans, r.bus_scans,
                 r.bus_scans_detected, r.false_buses, r.blocked, r.marked, r.true_positive);
    for (double e : r.mode_mean_3d_m) {
      if (std::isfinite(e)) std::fprintf(f, ",%.3f", e);
      else std::fputs(",", f);
    }
    std::fprintf(f, ",%d,%.3f,%.3f,%.3f,%d,%d\n", r.reused_log ? 1 : 0, r.simulate_s, r.solve_s, r.detect_s,
                 r.epoch_bus_checks, r.epoch_bus_held);
  }
  st = csv.value()->Close();
  if (!st.ok()) return st;
  auto table = OutputFile::Open(o.out_dir + "/table.txt");
  if (!table.ok()) return table.status();
  std::fputs(FormatMonteCarloTables(o, s).c_str(), table.value()->get());
  return table.value()->Close();
}

}  // namespace skygraph
