#include "apps/exclusion_sweep.h"

#include <algorithm>
#include <cstdio>
#include <set>

#include "apps/log_reader.h"
#include "apps/solve_mode.h"
#include "apps/solve_pipeline.h"
#include "core/file_util.h"
#include "core/rinex_obs.h"

namespace skygraph {

std::string ExclusionSweepOptions::Validate() const {
  if (!IsSolveMode(mode)) return "exclusion sweep: unknown mode '" + mode + "'";
  if (mode.size() < 3 || mode.compare(mode.size() - 3, 3, "_ne") != 0) {
    return "exclusion sweep: mode '" + mode + "' does not exclude marked satellites (a *_ne mode does)";
  }
  return progress.Validate();
}

Result<std::vector<SatId>> SatellitesSeen(const SolveConfig& base) {
  auto obs = RinexObsReader::Open(base.obs_path);
  if (!obs.ok()) return obs.status();
  std::set<SatId> seen;
  ObsEpoch epoch;
  int epochs = 0;
  while (obs.value()->Next(&epoch) && !(base.max_epochs > 0 && epochs >= base.max_epochs)) {
    ++epochs;
    for (const SatObservation& s : epoch.sats) {
      if (base.measurement.systems[static_cast<int>(s.sat.system())]) seen.insert(s.sat);
    }
  }
  return std::vector<SatId>(seen.begin(), seen.end());
}

Result<std::vector<SatId>> NlosMarkedSatellites(const std::string& nlos_csv) {
  auto marks = LosMarks::ReadCsv(nlos_csv);
  if (!marks.ok()) return marks.status();
  std::set<SatId> marked;
  for (const LosMark& m : marks->marks()) {
    if (m.state == LosState::kNlos) marked.insert(m.sat);
  }
  return std::vector<SatId>(marked.begin(), marked.end());
}

Result<std::vector<ExclusionRow>> RunExclusionSweep(const SolveConfig& base, const ExclusionSweepOptions& options) {
  using R = Result<std::vector<ExclusionRow>>;
  if (const std::string invalid = options.Validate(); !invalid.empty()) return R::Error(invalid);
  auto seen = SatellitesSeen(base);
  if (!seen.ok()) return seen.status();
  std::vector<ExclusionRow> rows = {{"none", {}, {}}};
  for (const SatId& s : seen.value()) rows.push_back({s.ToString(), {s}, {}});
  if (!options.lidar_set.empty()) {
    std::string name = "lidar:";
    for (const SatId& s : options.lidar_set) name += " " + s.ToString();
    rows.push_back({name, options.lidar_set, {}});
  }
  ProgressBar bar("sweep", "runs", options.progress);
  for (size_t i = 0; i < rows.size(); ++i) {
    SolveConfig c = base;
    c.modes = {options.mode};
    c.out_dir.clear();
    c.nlos_method.clear();
    c.nlos_file.clear();
    c.exclude_sats = rows[i].sats;
    c.progress.mode = ProgressMode::kOff;
    auto summary = RunSolve(c);
    if (!summary.ok()) return summary.status();
    rows[i].mode = summary->modes.front();
    bar.Update(static_cast<int64_t>(i + 1), static_cast<int64_t>(rows.size()));
  }
  std::stable_sort(rows.begin(), rows.end(), [](const ExclusionRow& a, const ExclusionRow& b) {
    const bool ta = a.mode.truth_solved > 0, tb = b.mode.truth_solved > 0;
    if (ta != tb) return ta;
    if (ta && a.mode.error_3d_m.mean != b.mode.error_3d_m.mean) return a.mode.error_3d_m.mean < b.mode.error_3d_m.mean;
    return a.excluded < b.excluded;
  });
  return rows;
}

Status WriteExclusionCsv(const std::string& path, const std::vector<ExclusionRow>& rows) {
  auto file = OutputFile::Open(path);
  if (!file.ok()) return file.status();
  std::FILE* f = file.value()->get();
  std::fputs("excluded,sats,epochs,solved,availability,truth_solved,mean_3d_m,std_3d_m,rms_3d_m,p95_3d_m,"
             "pct_below_15m,pct_below_30m,pct_above_40m\n",
             f);
  for (const ExclusionRow& r : rows) {
    std::string sats;
    for (const SatId& s : r.sats) sats += (sats.empty() ? "" : " ") + s.ToString();
    const ModeSummary& m = r.mode;
    std::fprintf(f, "%s,%s,%d,%d,%.6f,%d", r.excluded.c_str(), sats.c_str(), m.epochs, m.solved, m.availability,
                 m.truth_solved);
    if (m.truth_solved > 0) {
      std::fprintf(f, ",%.4f,%.4f,%.4f,%.4f,%.2f,%.2f,%.2f\n", m.error_3d_m.mean, m.error_3d_m.std, m.error_3d_m.rms,
                   m.error_3d_m.p95, m.pct_3d_below_15m, m.pct_3d_below_30m, m.pct_3d_above_40m);
    } else {
      std::fputs(",,,,,,,\n", f);
    }
  }
  return file.value()->Close();
}

std::string FormatExclusionTable(const std::vector<ExclusionRow>& rows) {
  std::string out;
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%-28s %7s %9s %8s %8s %8s %8s %8s\n", "excluded", "avail%", "mean3D_m", "std3D_m",
                "p95_m", "<15m%", "<30m%", ">40m%");
  out += buf;
  for (const ExclusionRow& r : rows) {
    const ModeSummary& m = r.mode;
    if (m.truth_solved > 0) {
      std::snprintf(buf, sizeof(buf), "%-28s %7.2f %9.2f %8.2f %8.2f %8.1f %8.1f %8.1f\n", r.excluded.c_str(),
                    100.0 * m.availability, m.error_3d_m.mean, m.error_3d_m.std, m.error_3d_m.p95, m.pct_3d_below_15m,
                    m.pct_3d_below_30m, m.pct_3d_above_40m);
    } else {
      std::snprintf(buf, sizeof(buf), "%-28s %7.2f %9s\n", r.excluded.c_str(), 100.0 * m.availability, "-");
    }
    out += buf;
  }
  return out;
}

}  // namespace skygraph
