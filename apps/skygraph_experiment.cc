// skygraph_experiment: the paper's experiment as one command. Simulates a
// scenario (or reuses a log already written), solves it with every mode of
// skygraph_solve (RunSolve), the NLOS-exclusion modes once per NLOS method,
// and prints the columns of the paper's Table II per mode plus the NLOS
// precision and recall against the simulator's blocked.csv. Every solve,
// graph and perception flag of skygraph_solve is accepted and passed on.
//
//   skygraph_experiment --flagfile=config/experiments/busstop.flags --out=DIR
//
// DIR/log         the simulated log (reused when its scenario is unchanged)
// DIR/*.pos,*.csv the first NLOS method's run (all modes), summary.json of all rows
// DIR/nlos_<m>/   the NLOS modes again with method m (and nlos_oracle/: blocked.csv as marks)
// DIR/table.txt   the printed table; DIR/experiment.json its numbers
// DIR/skygraph_experiment.flags the effective settings
//
// With --seeds=FIRST-LAST and a scene family as the scenario it runs the
// Monte-Carlo experiment instead (apps/montecarlo.h):
//   skygraph_experiment --flagfile=config/experiments/perception_montecarlo.flags --out=DIR
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "apps/flags/lidar_nlos_flags.h"
#include "apps/flags/program.h"
#include "apps/flags/simulation_flags.h"
#include "apps/flags/solve_flags.h"
#include "apps/log_reader.h"
#include "apps/montecarlo.h"
#include "apps/sim/simulator.h"
#include "apps/solve_pipeline.h"
#include "core/file_util.h"

namespace skygraph {
namespace {

using flags::Field;

// The experiment's own settings.
struct ExperimentOptions {
  std::string out;  // output directory
  std::string log;  // solve this existing log instead of simulating
  bool reuse_log = true;
  std::vector<std::string> nlos_modes{"wls_esf_ne"};              // modes run again per further NLOS method
  std::vector<std::string> nlos_methods{"paper", "geometric"};    // the first in the main run
  bool oracle = true;  // the NLOS modes with blocked.csv as the marks
  std::string seeds;        // Monte-Carlo over a scene family: seeds FIRST-LAST ("" = one scenario)
  bool keep_scans = false;  // Monte-Carlo: keep every scene's lidar/*.pcd after scoring
};

const flags::FlagGroup<ExperimentOptions>& ExperimentFlags() {
  using E = ExperimentOptions;
  static const flags::FlagGroup<E> group(
      "skygraph_experiment", "skygraph_experiment: the experiment",
      {
          Field("out", "output directory (created)", &E::out),
          Field("log", "solve this existing log instead of simulating (DIR/log)", &E::log),
          Field("reuse_log", "reuse DIR/log when it was written from the same effective scenario", &E::reuse_log),
          Field("nlos_modes", "modes that use NLOS marks: run again for every further NLOS method", &E::nlos_modes),
          Field("nlos_methods", "NLOS methods (perception): the first in the main run", &E::nlos_methods),
          Field("oracle", "also run the NLOS modes with blocked.csv as the marks (the upper bound of exclusion)",
                &E::oracle),
          Field("seeds",
                "Monte-Carlo over a scene family (--scenario of a --family): seeds FIRST-LAST, one scene each "
                "(config/experiments/perception_montecarlo.flags, docs/simulator.md)",
                &E::seeds),
          Field("keep_scans", "Monte-Carlo: keep every scene's lidar/*.pcd (about 130 MB a scene) after scoring",
                &E::keep_scans),
      });
  return group;
}

const flags::Program& ExperimentProgram() {
  static const flags::Program program{
      "skygraph_experiment",
      "simulate a scenario, solve it with every mode and NLOS method, print the paper's Table II "
      "(docs/simulator.md)",
      "skygraph_experiment --flagfile=config/experiments/busstop.flags --out=DIR\n"
      "skygraph_experiment --log=LOG --out=DIR [solve, graph and perception flags]",
      flags::Concat(flags::Concat({&ExperimentFlags(), &flags::ScenarioFlags()}, flags::SolveFlagGroups()),
                    flags::LidarMarkFlagGroups())};
  return program;
}

int Fail(int code, const std::string& message) {
  std::cerr << "skygraph_experiment: " << message << "\n";
  return code;
}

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

// --seeds: the Monte-Carlo experiment over the family (apps/montecarlo.h),
// every scene solved with the experiment's solve, graph and perception settings.
int MonteCarloMain(const ExperimentOptions& e, const SolveConfig& base) {
  MonteCarloOptions mc;
  Status st = ParseSeedRange(e.seeds, &mc.first_seed, &mc.last_seed);
  if (!st.ok()) return Fail(flags::kExitUsage, "--seeds: " + st.message());
  auto source = flags::ScenarioSourceFromFlags(SKYGRAPH_SOURCE_DIR);
  if (!source.ok()) return Fail(flags::kExitUsage, source.message());
  mc.scenario = source->scenario;
  mc.set = SplitList(source->set, '|');
  mc.out_dir = e.out;
  mc.modes = base.modes;
  if (!e.nlos_methods.empty()) mc.nlos_method = e.nlos_methods.front();
  mc.solve = base;
  mc.reuse_logs = e.reuse_log;
  mc.keep_scans = e.keep_scans;
  const std::string invalid = mc.Validate();
  if (!invalid.empty()) return Fail(flags::kExitUsage, invalid);
  auto summary = RunMonteCarlo(mc, stdout);
  if (!summary.ok()) return Fail(flags::kExitBadData, summary.message());
  std::cout << "\n" << FormatMonteCarloTables(mc, summary.value());
  return flags::kExitOk;
}

// DIR/log from the scenario (unless the same scenario wrote it already);
// the log directory, or the exit status of a failure.
int SimulateOrReuse(const ExperimentOptions& e, const sim::ScenarioOptions& o, std::string* log_dir) {
  *log_dir = e.out + "/log";
  const std::string expected = "# effective settings of the simulation\n" + o.ToFlags();
  if (e.reuse_log && PathExists(*log_dir + "/gnss/obs.rnx") &&
      ReadWholeFile(*log_dir + "/sim/scenario.flags") == expected) {
    std::cout << "reusing the log " << *log_dir << " (same scenario)\n";
    return flags::kExitOk;
  }
  auto report = sim::SimulateLog(o, *log_dir);
  if (!report.ok()) return Fail(flags::kExitBadData, report.message());
  std::cout << "simulated " << o.name << " -> " << *log_dir << ": " << report->Summary() << "\n";
  return flags::kExitOk;
}

// The printed table (paper Table II columns) and experiment.json.
std::string Table(const std::vector<Row>& rows, int epochs, int blocked_rows) {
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
  std::snprintf(buf, sizeof(buf),
                "epochs %d; bus-blocked satellite-epochs (blocked.csv) %d; errors over solved epochs with truth\n",
                epochs, blocked_rows);
  table += buf;
  for (const Row& r : rows) {
    if (r.nlos_source.empty() || !std::isfinite(wls_mean) || wls_mean <= 0.0) continue;
    std::snprintf(buf, sizeof(buf), "%s: mean 3D error %.2f m -> %.2f m (%+.1f %%) against wls_esf\n",
                  r.mode.name.c_str(), wls_mean, r.mode.error_3d_m.mean,
                  100.0 * (r.mode.error_3d_m.mean - wls_mean) / wls_mean);
    table += buf;
  }
  return table;
}

nlohmann::ordered_json ExperimentJson(const std::string& log_dir, int blocked_rows, const std::vector<Row>& rows) {
  nlohmann::ordered_json j = {{"log", log_dir}, {"blocked_satellite_epochs", blocked_rows}};
  nlohmann::ordered_json& out = j["rows"] = nlohmann::ordered_json::array();
  for (const Row& r : rows) {
    nlohmann::ordered_json row = {{"mode", r.mode.name},
                                  {"availability", r.mode.availability},
                                  {"mean_3d_m", r.mode.error_3d_m.mean},
                                  {"std_3d_m", r.mode.error_3d_m.std},
                                  {"pct_below_15m", r.mode.pct_3d_below_15m},
                                  {"pct_below_30m", r.mode.pct_3d_below_30m},
                                  {"pct_above_40m", r.mode.pct_3d_above_40m}};
    if (r.score.available) {
      row["nlos"] = {{"precision", r.score.score.precision()},
                     {"recall", r.score.score.recall()},
                     {"marked", r.score.score.marked},
                     {"blocked", r.score.score.blocked}};
    }
    out.push_back(row);
  }
  return j;
}

int Main() {
  ExperimentOptions e;
  Status st = ExperimentFlags().Apply(&e);
  if (!st.ok()) return Fail(flags::kExitUsage, st.message());
  if (e.out.empty()) return Fail(flags::kExitUsage, "give --out=DIR");
  if (flags::IsGiven("nlos_method")) {
    return Fail(flags::kExitUsage, "--nlos_method: the experiment runs every method of --nlos_methods");
  }
  auto base_or = flags::SolveConfigFromFlags(false);  // the NLOS method is set per run
  if (!base_or.ok()) return Fail(flags::kExitUsage, base_or.message());
  SolveConfig base = base_or.value();
  if (!e.seeds.empty()) {
    if (!MakeDirs(e.out)) return Fail(flags::kExitBadData, e.out + ": cannot create the output directory");
    st = flags::WriteEffectiveFlagFile(e.out + "/skygraph_experiment.flags", ExperimentProgram());
    if (!st.ok()) return Fail(flags::kExitBadData, st.message());
    return MonteCarloMain(e, base);
  }
  std::string log_dir = e.log;
  std::optional<sim::ScenarioOptions> scenario;
  if (log_dir.empty()) {
    auto o = flags::ScenarioFromFlags(SKYGRAPH_SOURCE_DIR);
    if (!o.ok()) return Fail(flags::kExitUsage, o.message());
    scenario = o.value();
  }
  if (!MakeDirs(e.out)) return Fail(flags::kExitBadData, e.out + ": cannot create the output directory");
  st = flags::WriteEffectiveFlagFile(e.out + "/skygraph_experiment.flags", ExperimentProgram());
  if (!st.ok()) return Fail(flags::kExitBadData, st.message());
  if (scenario) {
    const int rc = SimulateOrReuse(e, *scenario, &log_dir);
    if (rc != flags::kExitOk) return rc;
    if (!flags::IsGiven("systems")) {
      base.measurement.systems.fill(false);
      for (const std::string& s : SplitList(scenario->systems, ',')) {
        base.measurement.systems[static_cast<int>(*SystemFromLetter(s[0]))] = true;
      }
    }
  }
  auto paths = LocateLog(log_dir);
  if (!paths.ok()) return Fail(flags::kExitBadData, paths.message());
  base.obs_path = paths->obs;
  base.nav_paths = paths->nav;
  base.log_dir = log_dir;
  if (!paths->truth.empty()) {
    auto truth = Truth::ReadCsv(paths->truth);
    if (!truth.ok()) return Fail(flags::kExitBadData, truth.message());
    base.truth = std::make_shared<Truth>(std::move(truth.value()));
  }
  base.settings = {"program   : skygraph_experiment", "log       : " + log_dir};

  const auto is_nlos_mode = [&](const std::string& m) {
    return std::find(e.nlos_modes.begin(), e.nlos_modes.end(), m) != e.nlos_modes.end();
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
  main_run.out_dir = e.out;
  main_run.nlos_method = e.nlos_methods.empty() ? "" : e.nlos_methods.front();
  st = run(main_run, main_run.nlos_method);
  for (size_t i = 1; st.ok() && i < e.nlos_methods.size(); ++i) {
    SolveConfig c = base;
    c.modes = e.nlos_modes;
    c.nlos_method = e.nlos_methods[i];
    c.out_dir = e.out + "/nlos_" + e.nlos_methods[i];
    st = run(c, e.nlos_methods[i]);
  }
  if (st.ok() && e.oracle && !paths->blocked.empty()) {
    SolveConfig c = base;
    c.modes = e.nlos_modes;
    c.nlos_file = paths->blocked;
    c.out_dir = e.out + "/nlos_oracle";
    st = run(c, "oracle");
  }
  if (!st.ok()) return Fail(flags::kExitBadData, st.message());
  for (const Row& r : rows) merged.modes.push_back(r.mode);
  st = WriteSummaryJson(e.out + "/summary.json", merged, flags::SettingsJson(ExperimentProgram().groups));
  if (!st.ok()) return Fail(flags::kExitBadData, st.message());

  int blocked_rows = 0;
  if (!paths->blocked.empty()) {
    auto b = LosMarks::ReadCsv(paths->blocked);
    if (b.ok()) blocked_rows = static_cast<int>(b->size());
  }
  const std::string table = Table(rows, merged.epochs, blocked_rows);
  std::cout << table;
  std::ofstream(e.out + "/table.txt") << table;
  st = WriteJsonFile(e.out + "/experiment.json", ExperimentJson(log_dir, blocked_rows, rows));
  if (!st.ok()) return Fail(flags::kExitBadData, st.message());
  return flags::kExitOk;
}

}  // namespace
}  // namespace skygraph

int main(int argc, char** argv) {
  return skygraph::flags::RunProgram(skygraph::ExperimentProgram(), argc, argv, skygraph::Main);
}
