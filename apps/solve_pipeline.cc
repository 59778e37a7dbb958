#include "apps/solve_pipeline.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>

#include "core/constants.h"
#include "core/file_util.h"
#include "core/geodesy.h"
#include "core/text_format.h"
#include "factors/graph_solver.h"

namespace skygraph {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// The factor-graph modes: fgo (batch), window (sliding window), *_ne.
bool ParseGraphMode(const std::string& name, bool* batch, bool* ne) {
  if (name == "fgo" || name == "fgo_ne") *batch = true;
  else if (name == "window" || name == "window_ne") *batch = false;
  else return false;
  *ne = name.size() > 3 && name.compare(name.size() - 3, 3, "_ne") == 0;
  return true;
}

struct ModeRun {
  std::string name;
  SnapshotSolver solver;  // the mode's solver; for graph modes the snapshot that initialises them
  Eigen::Vector3d last_position = Eigen::Vector3d::Zero();
  std::unique_ptr<PosWriter> pos;
  std::unique_ptr<OutputFile> csv;
  std::unique_ptr<OutputFile> sats;
  ModeSummary summary;
  std::vector<double> err3d, errh;
  std::string line;  // reused formatting buffer
  // Graph modes.
  std::unique_ptr<WindowSolver> window;
  std::unique_ptr<BatchSolver> batch;
  std::vector<MeasurementSet> batch_sets;    // fgo: the log kept in memory
  std::vector<EpochSolution> batch_snapshots;
};

// Graph modes append the dynamics columns after the snapshot ones.
void WriteEpochCsvHeader(std::FILE* f, bool graph) {
  std::fputs("gps_week,gps_tow_s,solution_tow_s,usable,status,x_m,y_m,z_m,lat_deg,lon_deg,height_m,"
             "clock_gps_m,clock_glo_m,clock_gal_m,clock_bds_m,num_tracked,num_used,iterations,"
             "hdop,vdop,pdop,gdop,residual_rms_m,error_3d_m,error_h_m,error_v_m,used,rejected",
             f);
  if (graph) std::fputs(",vel_x_mps,vel_y_mps,vel_z_mps,vel_e_mps,vel_n_mps,vel_u_mps,clock_drift_mps,num_doppler_used,clock_jump", f);
  std::fputc('\n', f);
}

void WriteSatCsvHeader(std::FILE* f) {
  std::fputs("gps_week,gps_tow_s,sat,used,rejection,los,elevation_deg,azimuth_deg,cn0_dbhz,residual_m,"
             "sigma_m,iono_m,tropo_m\n",
             f);
}

// One row of <mode>.csv (columns: WriteEpochCsvHeader), formatted into *line.
void WriteEpochCsv(std::FILE* f, const EpochSolution& s, bool have_error, double e3, double eh, double ev,
                   const GraphEpochSolution* g, std::string* line) {
  const bool pos_ok = s.pos_ecef_m.norm() > 1.0;
  const Llh llh = pos_ok ? EcefToLlh(s.pos_ecef_m) : Llh{};
  std::string& l = *line;
  l.clear();
  const auto fixed = [&l](double v, int precision) {
    AppendFixed(&l, v, precision);
    l += ',';
  };
  const auto integer = [&l](long v) {
    AppendInt(&l, v);
    l += ',';
  };
  integer(s.time.week());
  fixed(s.time.tow_s(), 3);
  fixed(s.solution_time.tow_s(), 3);
  integer(s.usable ? 1 : 0);
  l += s.status;
  l += ',';
  for (int i = 0; i < 3; ++i) fixed(s.pos_ecef_m[i], 4);
  fixed(pos_ok ? llh.lat_rad * kRadToDeg : 0.0, 9);
  fixed(pos_ok ? llh.lon_rad * kRadToDeg : 0.0, 9);
  fixed(pos_ok ? llh.height_m : 0.0, 4);
  for (int i = 0; i < 4; ++i) fixed(s.clock_m[i], 4);
  integer(s.num_tracked);
  integer(s.num_used);
  integer(s.iterations);
  for (const double dop : {s.hdop, s.vdop, s.pdop, s.gdop}) fixed(dop, 3);
  fixed(s.residual_rms_m, 4);
  if (have_error) {
    fixed(e3, 4);
    fixed(eh, 4);
    fixed(ev, 4);
  } else {
    l += ",,,";
  }
  bool first = true;
  for (const SatReport& r : s.sats) {
    if (!r.used) continue;
    if (!first) l += ' ';
    l += r.sat.ToString();
    first = false;
  }
  l += ',';
  first = true;
  for (const SatReport& r : s.sats) {
    if (r.used) continue;
    if (!first) l += ' ';
    l += r.sat.ToString();
    l += ':';
    l += r.rejection == Rejection::kNone ? "not_solved" : RejectionName(r.rejection);
    first = false;
  }
  if (g != nullptr) {
    const Eigen::Vector3d v_enu =
        pos_ok ? Eigen::Vector3d(RotationEnuFromEcef(llh) * g->vel_ecef_mps) : Eigen::Vector3d::Zero();
    l += ',';
    for (int i = 0; i < 3; ++i) fixed(g->vel_ecef_mps[i], 4);
    for (int i = 0; i < 3; ++i) fixed(v_enu[i], 4);
    fixed(g->clock_drift_mps, 4);
    integer(g->num_doppler_used);
    AppendInt(&l, g->clock_jump ? 1 : 0);
  }
  l += '\n';
  std::fputs(l.c_str(), f);
}

void WriteSatCsv(std::FILE* f, const EpochSolution& s) {
  for (const SatReport& r : s.sats) {
    std::fprintf(f, "%d,%.3f,%s,%d,%s,%s,%.3f,%.3f,%.1f,%.4f,%.4f,%.4f,%.4f\n", s.time.week(), s.time.tow_s(),
                 r.sat.ToString().c_str(), r.used ? 1 : 0,
                 r.used ? "" : (r.rejection == Rejection::kNone ? "not_solved" : RejectionName(r.rejection)),
                 LosStateName(r.los), r.elevation_deg, r.azimuth_deg, r.cn0_dbhz, r.residual_m, r.sigma_m, r.iono_m,
                 r.tropo_m);
  }
}

void ApplyMarks(const SolveConfig& config, const LosMarks* marks, MeasurementSet* set, RunSummary* summary) {
  for (Measurement& m : set->meas) {
    for (const SatId& s : config.exclude_sats) {
      if (s == m.sat) {
        m.los.state = LosState::kNlos;
        m.los.reason = "manual";
        ++summary->nlos_marks_applied;
      }
    }
  }
  if (marks == nullptr) return;
  for (const LosMark* mark : marks->At(set->time, config.nlos_time_tolerance_s)) {
    bool matched = false;
    for (Measurement& m : set->meas) {
      if (m.sat != mark->sat) continue;
      matched = true;
      m.los.state = mark->state;
      m.los.reason = mark->reason;
      if (mark->state == LosState::kNlos) ++summary->nlos_marks_applied;
    }
    if (!matched) ++summary->nlos_marks_unmatched;
  }
}

// One epoch's solution of a mode: truth error, statistics, outputs.
void Record(const SolveConfig& config, const EpochSolution& sol, const GraphEpochSolution* g, ModeRun* run) {
  ++run->summary.epochs;
  bool have_truth = false;
  double e3 = 0, eh = 0, ev = 0;
  Eigen::Vector3d truth_pos;
  if (config.truth && config.truth->At(sol.solution_time, &truth_pos, config.truth_max_gap_s)) {
    have_truth = true;
    ++run->summary.truth_epochs;
  }
  if (sol.usable) {
    ++run->summary.solved;
    if (have_truth) {
      const Eigen::Vector3d d = EcefToEnu(sol.pos_ecef_m, truth_pos);
      e3 = d.norm();
      eh = d.head<2>().norm();
      ev = d.z();
      ++run->summary.truth_solved;
      run->err3d.push_back(e3);
      run->errh.push_back(eh);
    }
    if (run->pos) {
      PosRecord rec;
      rec.time = sol.solution_time;
      rec.pos_ecef_m = sol.pos_ecef_m;
      rec.num_sats = sol.num_used;
      rec.cov_ecef_m2 = sol.cov_ecef_m2;
      run->pos->Write(rec);
    }
  }
  if (run->csv) WriteEpochCsv(run->csv->get(), sol, have_truth && sol.usable, e3, eh, ev, g, &run->line);
  if (run->sats) WriteSatCsv(run->sats->get(), sol);
}

double Pct(int num, int den) { return den > 0 ? 100.0 * num / den : 0.0; }

}  // namespace

std::string SolveConfig::Validate() const {
  if (obs_path.empty()) return "no observation file given";
  if (nav_paths.empty()) return "no navigation file given";
  if (modes.empty()) return "no mode given";
  for (const std::string& m : modes) {
    SnapshotMode mode;
    bool batch = false, ne = false;
    if (!ParseSnapshotMode(m, &mode) && !ParseGraphMode(m, &batch, &ne)) {
      return "unknown mode '" + m + "' (ls, ls_esf, wls_esf, wls_esf_ne, fgo, fgo_ne, window, window_ne)";
    }
  }
  if (!nlos_method.empty()) {
    if (nlos_method != "paper" && nlos_method != "geometric") {
      return "unknown NLOS method '" + nlos_method + "' (paper, geometric)";
    }
    if (log_dir.empty()) return "NLOS marks from LiDAR (--nlos_method) need a log (--log)";
  }
  std::string v = measurement.Validate();
  if (!v.empty()) return v;
  if (!nlos_method.empty()) {
    v = lidar.Validate();
    if (!v.empty()) return v;
  }
  v = graph.Validate();
  if (!v.empty()) return v;
  return snapshot.Validate();
}

Result<RunSummary> RunSolve(const SolveConfig& config) {
  const auto t0 = Clock::now();
  const std::string invalid = config.Validate();
  if (!invalid.empty()) return Result<RunSummary>::Error(invalid);
  RunSummary summary;
  summary.has_truth = config.truth != nullptr;

  // Navigation data, merged.
  auto nav_result = ReadRinexNavFiles(config.nav_paths, &summary.nav_stats);
  if (!nav_result.ok()) return nav_result.status();
  const NavData& nav = nav_result.value();
  if (nav.NumKepler() + nav.NumGlonass() == 0) {
    return Result<RunSummary>::Error(config.nav_paths.front() + ": no usable ephemeris in the navigation file(s)");
  }
  std::unique_ptr<LosMarks> marks;
  if (!config.nlos_file.empty()) {
    auto m = LosMarks::ReadCsv(config.nlos_file);
    if (!m.ok()) return m.status();
    marks = std::make_unique<LosMarks>(std::move(m.value()));
  }
  auto obs_result = RinexObsReader::Open(config.obs_path);
  if (!obs_result.ok()) return obs_result.status();
  RinexObsReader& obs = *obs_result.value();

  // The log's LiDAR (NLOS marks, paper section III) and its blocked.csv (their score).
  std::unique_ptr<LidarNlosMarker> lidar;
  std::unique_ptr<LosMarks> blocked;
  std::unique_ptr<OutputFile> nlos_csv;
  if (!config.log_dir.empty()) {
    auto log = LocateLog(config.log_dir);
    if (!log.ok()) return log.status();
    if (!log->blocked.empty()) {
      auto b = LosMarks::ReadCsv(log->blocked);
      if (!b.ok()) return b.status();
      blocked = std::make_unique<LosMarks>(std::move(b.value()));
      summary.has_nlos_score = true;
    }
    if (!config.nlos_method.empty()) {
      if (log->lidar_index.empty()) {
        return Result<RunSummary>::Error(config.log_dir + "/lidar/index.csv: missing (--nlos_method=" +
                                         config.nlos_method + " needs the log's LiDAR scans)");
      }
      LidarNlosOptions lo = config.lidar;
      lo.method = config.nlos_method;
      auto marker = LidarNlosMarker::Open(log.value(), lo);
      if (!marker.ok()) return marker.status();
      lidar = std::move(marker.value());
      if (!config.out_dir.empty()) {
        auto f = OutputFile::Open(config.out_dir + "/nlos.csv");
        if (!f.ok()) return f.status();
        nlos_csv = std::move(f.value());
        std::fputs("gps_week,gps_tow_s,sat,state,reason\n", nlos_csv->get());
      }
    }
  }
  Eigen::Vector3d lidar_position = obs.header().approx_position_ecef_m;  // where the skyplot is seen from
  const SnapshotSolver geometry_solver(SnapshotOptions{});
  std::vector<LosMark> lidar_marks;

  std::vector<std::unique_ptr<ModeRun>> runs;
  for (const std::string& name : config.modes) {
    SnapshotOptions opt = config.snapshot;
    bool graph_batch = false, graph_ne = false;
    const bool graph = ParseGraphMode(name, &graph_batch, &graph_ne);
    if (graph) opt.mode = graph_ne ? SnapshotMode::kWlsEsfNe : SnapshotMode::kWlsEsf;
    else ParseSnapshotMode(name, &opt.mode);
    auto run = std::make_unique<ModeRun>(ModeRun{name, SnapshotSolver(opt), obs.header().approx_position_ecef_m,
                                                 nullptr, nullptr, nullptr, ModeSummary{}, {}, {}, {},
                                                 nullptr, nullptr, {}, {}});
    run->summary.name = name;
    if (graph) {
      GraphOptions g = config.graph;
      g.snapshot = config.snapshot;
      g.nlos_exclusion = graph_ne;
      if (graph_batch) run->batch = std::make_unique<BatchSolver>(g, nav, config.measurement);
      else run->window = std::make_unique<WindowSolver>(g, nav, config.measurement);
    }
    if (!config.out_dir.empty()) {
      std::vector<std::string> header = {"program   : skygraph_solve", "mode      : " + name,
                                         "obs file  : " + config.obs_path};
      for (const std::string& n : config.nav_paths) header.push_back("nav file  : " + n);
      for (const std::string& s : config.settings) header.push_back("setting   : " + s);
      auto pos = PosWriter::Open(config.out_dir + "/" + name + ".pos", config.pos_format, header);
      if (!pos.ok()) return pos.status();
      run->pos = std::move(pos.value());
      auto csv = OutputFile::Open(config.out_dir + "/" + name + ".csv");
      if (!csv.ok()) return csv.status();
      run->csv = std::move(csv.value());
      WriteEpochCsvHeader(run->csv->get(), graph);
      if (config.write_sat_csv) {
        auto sats = OutputFile::Open(config.out_dir + "/" + name + "_sats.csv");
        if (!sats.ok()) return sats.status();
        run->sats = std::move(sats.value());
        WriteSatCsvHeader(run->sats->get());
      }
    }
    runs.push_back(std::move(run));
  }
  summary.read_time_s = Seconds(t0, Clock::now());

  ObsEpoch epoch;
  while (obs.Next(&epoch)) {
    if (config.max_epochs > 0 && summary.epochs >= config.max_epochs) break;
    ++summary.epochs;
    MeasurementSet set = BuildMeasurementSet(epoch, nav, config.measurement);
    ApplyMarks(config, marks.get(), &set, &summary);
    if (lidar) {
      // Satellite directions from the antenna: any position within a few km
      // gives them to < 0.01 deg; the previous epoch's, else a fresh solve.
      if (lidar_position.norm() < 6.0e6) {
        MeasurementSet copy = set;
        const EpochSolution s0 = geometry_solver.Solve(nav, config.measurement, Eigen::Vector3d::Zero(), &copy);
        if (s0.usable) lidar_position = s0.pos_ecef_m;
      }
      if (lidar_position.norm() >= 6.0e6) {
        UpdateGeometry(lidar_position, nav, config.measurement, &set);
        lidar_marks.clear();
        auto served = lidar->Mark(&set, &lidar_marks, MotionFromSet(set, lidar_position));
        if (!served.ok()) return served.status();
        if (served.value()) ++summary.lidar_epochs;
        for (const LosMark& m : lidar_marks) {
          if (m.state == LosState::kNlos) ++summary.nlos_marks_applied;
          if (nlos_csv) {
            std::fprintf(nlos_csv->get(), "%d,%.3f,%s,%s,%s\n", m.time.week(), m.time.tow_s(),
                         m.sat.ToString().c_str(), LosStateName(m.state), m.reason.c_str());
          }
        }
      }
    }
    if (blocked) ScoreEpoch(set, blocked->At(set.time, config.nlos_time_tolerance_s), &summary.nlos);
    for (auto& run : runs) {
      const auto ts = Clock::now();
      if (lidar && run->last_position.norm() > 6.0e6) lidar_position = run->last_position;
      if (run->window || run->batch) {
        // Graph modes: the snapshot solution initialises the epoch's states.
        MeasurementSet graph_set = set;
        const EpochSolution snap = run->solver.Solve(nav, config.measurement, run->last_position, &graph_set);
        if (snap.usable) run->last_position = snap.pos_ecef_m;
        if (run->window) {
          const std::vector<GraphEpochSolution> out = run->window->AddEpoch(graph_set, snap);
          run->summary.time_s += Seconds(ts, Clock::now());
          for (const GraphEpochSolution& g : out) Record(config, g.sol, &g, run.get());
        } else {
          run->batch_sets.push_back(std::move(graph_set));
          run->batch_snapshots.push_back(snap);
          run->summary.time_s += Seconds(ts, Clock::now());
        }
        continue;
      }
      const EpochSolution sol = run->solver.Solve(nav, config.measurement, run->last_position, &set);
      run->summary.time_s += Seconds(ts, Clock::now());
      if (sol.usable) run->last_position = sol.pos_ecef_m;
      Record(config, sol, nullptr, run.get());
    }
  }
  summary.obs_stats = obs.stats();
  if (lidar) summary.lidar_scans_detected = lidar->scans_detected();
  if (nlos_csv) {
    Status st = nlos_csv->Close();
    if (!st.ok()) return st;
  }
  for (auto& run : runs) {
    const auto ts = Clock::now();
    std::vector<GraphEpochSolution> out;
    if (run->window) out = run->window->Flush();
    if (run->batch) {
      out = run->batch->Solve(run->batch_sets, run->batch_snapshots);
      run->batch_sets.clear();
      run->batch_snapshots.clear();
    }
    run->summary.time_s += Seconds(ts, Clock::now());
    for (const GraphEpochSolution& g : out) Record(config, g.sol, &g, run.get());
  }
  for (auto& run : runs) {
    ModeSummary& s = run->summary;
    s.availability = s.epochs > 0 ? static_cast<double>(s.solved) / s.epochs : 0.0;
    int below15 = 0, below30 = 0, above40 = 0;
    for (double e : run->err3d) {
      below15 += e < 15.0;
      below30 += e < 30.0;
      above40 += e > 40.0;
    }
    s.pct_3d_below_15m = Pct(below15, static_cast<int>(run->err3d.size()));
    s.pct_3d_below_30m = Pct(below30, static_cast<int>(run->err3d.size()));
    s.pct_3d_above_40m = Pct(above40, static_cast<int>(run->err3d.size()));
    s.error_3d_m = ComputeErrorStats(run->err3d);
    s.error_h_m = ComputeErrorStats(run->errh);
    if (run->pos) {
      Status st = run->pos->Close();
      if (!st.ok()) return st;
    }
    if (run->csv) {
      Status st = run->csv->Close();
      if (!st.ok()) return st;
    }
    if (run->sats) {
      Status st = run->sats->Close();
      if (!st.ok()) return st;
    }
    summary.modes.push_back(s);
  }
  summary.total_time_s = Seconds(t0, Clock::now());
  return summary;
}

namespace {
void JsonStats(std::FILE* f, const char* name, const ErrorStats& e) {
  std::fprintf(f, "\"%s\": {\"mean\": %.4f, \"std\": %.4f, \"rms\": %.4f, \"p50\": %.4f, \"p95\": %.4f, \"max\": %.4f}",
               name, e.mean, e.std, e.rms, e.p50, e.p95, e.max);
}
}  // namespace

Status WriteSummaryJson(const std::string& path, const RunSummary& s) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return Status::Error(path + ": cannot write: " + std::strerror(errno));
  std::fprintf(f, "{\n  \"modes\": {\n");
  for (size_t i = 0; i < s.modes.size(); ++i) {
    const ModeSummary& m = s.modes[i];
    std::fprintf(f, "    \"%s\": {\"epochs\": %d, \"solved\": %d, \"availability\": %.6f", m.name.c_str(), m.epochs,
                 m.solved, m.availability);
    if (s.has_truth) {
      std::fprintf(f, ", \"truth_epochs\": %d, \"truth_solved\": %d, \"truth_availability\": %.6f, ", m.truth_epochs,
                   m.truth_solved, m.truth_epochs > 0 ? static_cast<double>(m.truth_solved) / m.truth_epochs : 0.0);
      JsonStats(f, "error_3d_m", m.error_3d_m);
      std::fputs(", ", f);
      JsonStats(f, "error_h_m", m.error_h_m);
      std::fprintf(f, ", \"pct_3d_below_15m\": %.4f, \"pct_3d_below_30m\": %.4f, \"pct_3d_above_40m\": %.4f",
                   m.pct_3d_below_15m, m.pct_3d_below_30m, m.pct_3d_above_40m);
    }
    std::fprintf(f, ", \"solver_time_s\": %.6f}%s\n", m.time_s, i + 1 < s.modes.size() ? "," : "");
  }
  std::fprintf(f, "  },\n");
  std::fprintf(f,
               "  \"input\": {\"epochs\": %d, \"epochs_skipped\": %d, \"event_records\": %d, "
               "\"satellites_without_code\": %d, \"nav_records\": %d, \"nav_records_skipped\": %d, "
               "\"nlos_marks_applied\": %d, \"nlos_marks_unmatched\": %d},\n",
               s.epochs, s.obs_stats.epochs_skipped, s.obs_stats.event_records, s.obs_stats.satellites_without_code,
               s.nav_stats.records, s.nav_stats.records_skipped, s.nlos_marks_applied, s.nlos_marks_unmatched);
  if (s.has_nlos_score) {
    std::fprintf(f,
                 "  \"nlos\": {\"precision\": %.6f, \"recall\": %.6f, \"marked\": %d, \"blocked\": %d, "
                 "\"true_positive\": %d, \"epochs\": %d, \"lidar_epochs\": %d},\n",
                 s.nlos.precision(), s.nlos.recall(), s.nlos.marked, s.nlos.blocked, s.nlos.true_positive,
                 s.nlos.epochs, s.lidar_epochs);
  }
  std::fprintf(f, "  \"time_s\": {\"read_nav\": %.4f, \"total\": %.4f}\n}\n", s.read_time_s, s.total_time_s);
  const bool bad = std::ferror(f) != 0;
  if (std::fclose(f) != 0 || bad) return Status::Error(path + ": write error");
  return Status::Ok();
}

std::string FormatSummaryTable(const RunSummary& s) {
  std::string out;
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%-12s %7s %7s %7s", "mode", "epochs", "solved", "avail%");
  out += buf;
  if (s.has_truth) {
    std::snprintf(buf, sizeof(buf), " %8s %8s %8s %8s %8s %7s %7s %7s", "mean3D", "std3D", "rms3D", "p95_3D",
                  "rmsH", "<15m%", "<30m%", ">40m%");
    out += buf;
  }
  out += "\n";
  for (const ModeSummary& m : s.modes) {
    std::snprintf(buf, sizeof(buf), "%-12s %7d %7d %7.2f", m.name.c_str(), m.epochs, m.solved, 100.0 * m.availability);
    out += buf;
    if (s.has_truth) {
      std::snprintf(buf, sizeof(buf), " %8.2f %8.2f %8.2f %8.2f %8.2f %7.2f %7.2f %7.2f", m.error_3d_m.mean,
                    m.error_3d_m.std, m.error_3d_m.rms, m.error_3d_m.p95, m.error_h_m.rms, m.pct_3d_below_15m,
                    m.pct_3d_below_30m, m.pct_3d_above_40m);
      out += buf;
    }
    out += "\n";
  }
  std::snprintf(buf, sizeof(buf), "epochs read %d, skipped %d; errors over %s\n", s.epochs, s.obs_stats.epochs_skipped,
                s.has_truth ? "solved epochs with truth (metres)" : "- (no truth given)");
  out += buf;
  if (s.has_nlos_score) {
    std::snprintf(buf, sizeof(buf),
                  "NLOS marks vs blocked.csv: precision %.3f, recall %.3f (marked %d, blocked %d, LiDAR epochs %d)\n",
                  s.nlos.precision(), s.nlos.recall(), s.nlos.marked, s.nlos.blocked, s.lidar_epochs);
    out += buf;
  }
  return out;
}

}  // namespace skygraph
