// skygraph_experiment: the paper's experiment as one command. Simulates a
// scenario (or reuses a log already written), solves it with every mode of
// skygraph_solve (RunSolve), the NLOS-exclusion modes once per NLOS method,
// and prints the columns of the paper's Table II per mode plus the NLOS
// precision and recall against the simulator's blocked.csv.
//
//   skygraph_experiment --flagfile=config/experiments/busstop.flags --out=DIR
//
// DIR/log         the simulated log (reused when its scenario is unchanged)
// DIR/*.pos,*.csv the first NLOS method's run (all modes), summary.json of all rows
// DIR/nlos_<m>/   the NLOS modes again with method m (and nlos_oracle/: blocked.csv as marks)
// DIR/table.txt   the printed table; DIR/experiment.json its numbers
//
// With --seeds=FIRST-LAST and a scene family as the scenario it runs the
// Monte-Carlo experiment instead (apps/montecarlo.h):
//   skygraph_experiment --flagfile=config/experiments/perception_montecarlo.flags --out=DIR
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "apps/log_reader.h"
#include "apps/montecarlo.h"
#include "apps/sim/family.h"
#include "apps/sim/simulator.h"
#include "apps/solve_pipeline.h"
#include "core/file_util.h"

DEFINE_string(scenario, "config/scenarios/busstop_static.flags", "scenario file to simulate");
DEFINE_string(out, "", "output directory (created)");
DEFINE_string(log, "", "solve this existing log instead of simulating (DIR/log)");
DEFINE_bool(reuse_log, true, "reuse DIR/log when it was written from the same effective scenario");
DEFINE_int64(seed, -1, "random seed of the simulation; -1 keeps the scenario's");
DEFINE_string(set, "", "scenario flags overriding the file, '|' separated, e.g. \"duration_s=60|lidar_azimuth_step_deg=0.4\"");
DEFINE_string(modes, "ls,ls_esf,wls_esf,wls_esf_ne", "modes of the main run (skygraph_solve names)");
DEFINE_string(nlos_modes, "wls_esf_ne", "modes that use NLOS marks: run again for every further NLOS method");
DEFINE_string(nlos_methods, "paper,geometric", "NLOS methods (perception): the first in the main run");
DEFINE_bool(oracle, true, "also run the NLOS modes with blocked.csv as the marks (the upper bound of exclusion)");
DEFINE_double(elevation_mask_deg, 20.0, "elevation filter of the *_esf modes, degrees (Table I)");
DEFINE_double(cn0_mask_dbhz, 20.0, "C/N0 filter of the *_esf modes, dB-Hz");
DEFINE_string(seeds, "", "Monte-Carlo over a scene family (--scenario of a --family): seeds FIRST-LAST, one scene each "
                         "(config/experiments/perception_montecarlo.flags, docs/simulator.md)");
DEFINE_bool(keep_scans, false, "Monte-Carlo: keep every scene's lidar/*.pcd (about 130 MB a scene) after scoring");

namespace skygraph {
namespace {

// NLOS marks of a run against blocked.csv (RunSummary::nlos, apps/nlos_score.h).
struct MarkScore {
  bool available = false;
  NlosScore score;
};

struct Row {
  ModeSummary mode;
  std::string nlos_source;  // "", method name, "oracle"
  MarkScore score;
};

// The scenario file, looked up in the source tree when not found from here
// (a flag file's relative paths are relative to the repository root).
std::string ScenarioPath() {
  const std::string& path = FLAGS_scenario;
  if (!PathExists(path) && !path.empty() && path[0] != '/' && PathExists(std::string(SKYGRAPH_SOURCE_DIR) + "/" + path)) {
    return std::string(SKYGRAPH_SOURCE_DIR) + "/" + path;  // run from outside the repository
  }
  return path;
}

// --seeds: the Monte-Carlo experiment over the family (apps/montecarlo.h).
int MonteCarloMain() {
  MonteCarloOptions mc;
  const Status seeds = ParseSeedRange(FLAGS_seeds, &mc.first_seed, &mc.last_seed);
  if (!seeds.ok()) {
    std::cerr << "skygraph_experiment: " << seeds.message() << "\n";
    return 2;
  }
  mc.scenario = ScenarioPath();
  mc.set = SplitList(FLAGS_set, '|');
  mc.out_dir = FLAGS_out;
  mc.modes = SplitList(FLAGS_modes, ',');
  const std::vector<std::string> methods = SplitList(FLAGS_nlos_methods, ',');
  if (!methods.empty()) mc.nlos_method = methods.front();
  mc.elevation_mask_deg = FLAGS_elevation_mask_deg;
  mc.cn0_mask_dbhz = FLAGS_cn0_mask_dbhz;
  mc.reuse_logs = FLAGS_reuse_log;
  mc.keep_scans = FLAGS_keep_scans;
  auto summary = RunMonteCarlo(mc, stdout);
  if (!summary.ok()) {
    std::cerr << "skygraph_experiment: " << summary.message() << "\n";
    return 1;
  }
  std::cout << "\n" << FormatMonteCarloTables(mc, summary.value());
  return 0;
}

int Main() {
  if (FLAGS_out.empty()) {
    std::cerr << "skygraph_experiment: give --out=DIR\n";
    return 2;
  }
  if (!MakeDirs(FLAGS_out)) {
    std::cerr << "skygraph_experiment: " << FLAGS_out << ": cannot create the output directory\n";
    return 2;
  }
  if (!FLAGS_seeds.empty()) return MonteCarloMain();
  std::string log_dir = FLAGS_log;
  std::string systems = "G,C,E";
  if (log_dir.empty()) {
    auto scenario = sim::ReadScenarioFile(ScenarioPath());
    if (!scenario.ok()) {
      std::cerr << "skygraph_experiment: " << scenario.message() << "\n";
      return 2;
    }
    sim::ScenarioOptions o = scenario.value();
    for (const std::string& item : SplitList(FLAGS_set, '|')) {
      const Status st = sim::ApplyScenarioFlag(item, "--set: ", 0, &o);
      if (!st.ok()) {
        std::cerr << "skygraph_experiment: " << st.message() << "\n";
        return 2;
      }
    }
    if (FLAGS_seed >= 0) o.seed = static_cast<uint64_t>(FLAGS_seed);
    auto drawn = sim::DrawScenario(o);  // a family's scene (its seed), else the scenario itself
    if (!drawn.ok()) {
      std::cerr << "skygraph_experiment: " << drawn.message() << "\n";
      return 2;
    }
    o = drawn.value();
    const std::string invalid = o.Validate();
    if (!invalid.empty()) {
      std::cerr << "skygraph_experiment: " << invalid << "\n";
      return 2;
    }
    systems = o.systems;
    log_dir = FLAGS_out + "/log";
    const std::string flags_path = log_dir + "/sim/scenario.flags";
    const std::string expected = "# effective settings of the simulation\n" + o.ToFlags();
    if (FLAGS_reuse_log && PathExists(log_dir + "/gnss/obs.rnx") && ReadWholeFile(flags_path) == expected) {
      std::cout << "reusing the log " << log_dir << " (same scenario)\n";
    } else {
      auto report = sim::SimulateLog(o, log_dir);
      if (!report.ok()) {
        std::cerr << "skygraph_experiment: " << report.message() << "\n";
        return 1;
      }
      std::cout << "simulated " << o.name << " -> " << log_dir << ": " << report->Summary() << "\n";
    }
  }
  auto paths = LocateLog(log_dir);
  if (!paths.ok()) {
    std::cerr << "skygraph_experiment: " << paths.message() << "\n";
    return 1;
  }
  SolveConfig base;
  base.obs_path = paths->obs;
  base.nav_paths = paths->nav;
  base.log_dir = log_dir;
  base.measurement.systems.fill(false);
  for (const std::string& s : SplitList(systems, ',')) base.measurement.systems[static_cast<int>(*SystemFromLetter(s[0]))] = true;
  base.snapshot.elevation_mask_deg = FLAGS_elevation_mask_deg;
  base.snapshot.cn0_mask_dbhz = FLAGS_cn0_mask_dbhz;
  if (!paths->truth.empty()) {
    auto truth = Truth::ReadCsv(paths->truth);
    if (!truth.ok()) {
      std::cerr << "skygraph_experiment: " << truth.message() << "\n";
      return 1;
    }
    base.truth = std::make_shared<Truth>(std::move(truth.value()));
  }
  base.settings = {"program   : skygraph_experiment", "log       : " + log_dir};

  const std::vector<std::string> methods = SplitList(FLAGS_nlos_methods, ',');
  const std::vector<std::string> nlos_modes = SplitList(FLAGS_nlos_modes, ',');
  const auto is_nlos_mode = [&](const std::string& m) {
    return std::find(nlos_modes.begin(), nlos_modes.end(), m) != nlos_modes.end();
  };
  std::vector<Row> rows;
  RunSummary merged;
  const auto run = [&](SolveConfig c, const std::string& source) -> Status {
    if (!MakeDirs(c.out_dir)) return Status::Error(c.out_dir + ": cannot create");
    auto s = RunSolve(c);
    if (!s.ok()) return s.status();
    for (const std::string& m : s->obs_stats.messages) std::cerr << "warning: " << m << "\n";
    MarkScore score;  // the oracle's marks are blocked.csv itself: not scored
    score.available = source != "oracle" && !source.empty() && s->has_nlos_score;
    score.score = s->nlos;
    if (!source.empty() && s->nlos_marks_applied == 0) {
      std::cerr << "warning: NLOS source '" << source << "' marked no satellite in " << c.out_dir << "\n";
    }
    for (ModeSummary m : s->modes) {
      const bool nlos = is_nlos_mode(m.name) && !source.empty();
      if (nlos) m.name += "_" + source;
      rows.push_back(Row{m, nlos ? source : "", nlos ? score : MarkScore()});
    }
    if (merged.modes.empty()) {
      merged = s.value();
      merged.modes.clear();
    }
    return Status::Ok();
  };
  SolveConfig main_run = base;
  main_run.modes = SplitList(FLAGS_modes, ',');
  main_run.out_dir = FLAGS_out;
  main_run.nlos_method = methods.empty() ? "" : methods.front();
  Status st = run(main_run, main_run.nlos_method);
  for (size_t i = 1; st.ok() && i < methods.size(); ++i) {
    SolveConfig c = base;
    c.modes = nlos_modes;
    c.nlos_method = methods[i];
    c.out_dir = FLAGS_out + "/nlos_" + methods[i];
    st = run(c, methods[i]);
  }
  if (st.ok() && FLAGS_oracle && !paths->blocked.empty()) {
    SolveConfig c = base;
    c.modes = nlos_modes;
    c.nlos_file = paths->blocked;
    c.out_dir = FLAGS_out + "/nlos_oracle";
    st = run(c, "oracle");
  }
  if (!st.ok()) {
    std::cerr << "skygraph_experiment: " << st.message() << "\n";
    return 1;
  }
  for (const Row& r : rows) merged.modes.push_back(r.mode);
  st = WriteSummaryJson(FLAGS_out + "/summary.json", merged);
  if (!st.ok()) {
    std::cerr << "skygraph_experiment: " << st.message() << "\n";
    return 1;
  }

  // The table (paper Table II columns).
  std::string table;
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%-24s %7s %9s %8s %8s %8s %8s %10s %7s\n", "mode", "avail%", "mean3D_m", "std3D_m",
                "<15m%", "<30m%", ">40m%", "nlos_prec", "recall");
  table += buf;
  double wls_mean = NAN;
  for (const Row& r : rows) {
    const ModeSummary& m = r.mode;
    std::string prec = "-", rec = "-";
    if (r.score.available) {  // n/a: nothing marked (precision) or nothing blocked (recall)
      std::snprintf(buf, sizeof(buf), "%.3f", r.score.score.precision());
      prec = r.score.score.marked > 0 ? buf : "n/a";
      std::snprintf(buf, sizeof(buf), "%.3f", r.score.score.recall());
      rec = r.score.score.blocked > 0 ? buf : "n/a";
    }
    std::snprintf(buf, sizeof(buf), "%-24s %7.2f %9.2f %8.2f %8.1f %8.1f %8.1f %10s %7s\n", m.name.c_str(),
                  100.0 * m.availability, m.error_3d_m.mean, m.error_3d_m.std, m.pct_3d_below_15m, m.pct_3d_below_30m,
                  m.pct_3d_above_40m, prec.c_str(), rec.c_str());
    table += buf;
    if (m.name == "wls_esf") wls_mean = m.error_3d_m.mean;
  }
  int blocked_rows = 0;
  if (!paths->blocked.empty()) {
    auto b = LosMarks::ReadCsv(paths->blocked);
    if (b.ok()) blocked_rows = static_cast<int>(b->size());
  }
  std::snprintf(buf, sizeof(buf), "epochs %d; bus-blocked satellite-epochs (blocked.csv) %d; errors over solved epochs with truth\n",
                merged.epochs, blocked_rows);
  table += buf;
  for (const Row& r : rows) {
    if (r.nlos_source.empty() || !std::isfinite(wls_mean) || wls_mean <= 0.0) continue;
    std::snprintf(buf, sizeof(buf), "%s: mean 3D error %.2f m -> %.2f m (%+.1f %%) against wls_esf\n", r.mode.name.c_str(),
                  wls_mean, r.mode.error_3d_m.mean, 100.0 * (r.mode.error_3d_m.mean - wls_mean) / wls_mean);
    table += buf;
  }
  std::cout << table;
  std::ofstream(FLAGS_out + "/table.txt") << table;
  std::ofstream json(FLAGS_out + "/experiment.json");
  json << "{\n  \"log\": \"" << log_dir << "\",\n  \"blocked_satellite_epochs\": " << blocked_rows << ",\n  \"rows\": [\n";
  for (size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    std::snprintf(buf, sizeof(buf),
                  "    {\"mode\": \"%s\", \"availability\": %.6f, \"mean_3d_m\": %.4f, \"std_3d_m\": %.4f, "
                  "\"pct_below_15m\": %.3f, \"pct_below_30m\": %.3f, \"pct_above_40m\": %.3f",
                  r.mode.name.c_str(), r.mode.availability, r.mode.error_3d_m.mean, r.mode.error_3d_m.std,
                  r.mode.pct_3d_below_15m, r.mode.pct_3d_below_30m, r.mode.pct_3d_above_40m);
    json << buf;
    if (r.score.available) {
      std::snprintf(buf, sizeof(buf), ", \"nlos\": {\"precision\": %.4f, \"recall\": %.4f, \"marked\": %d, \"blocked\": %d}",
                    r.score.score.precision(), r.score.score.recall(), r.score.score.marked, r.score.score.blocked);
      json << buf;
    }
    json << "}" << (i + 1 < rows.size() ? "," : "") << "\n";
  }
  json << "  ]\n}\n";
  return 0;
}

}  // namespace
}  // namespace skygraph

int main(int argc, char** argv) {
  gflags::SetUsageMessage("skygraph_experiment --flagfile=config/experiments/busstop.flags --out=DIR");
  gflags::ParseCommandLineFlags(&argc, &argv, true);
  google::InitGoogleLogging(argv[0]);
  return skygraph::Main();
}
