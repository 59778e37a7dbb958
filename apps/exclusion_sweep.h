// The paper's Table III: wls_esf with satellites excluded at every epoch
// (run as wls_esf_ne with only those satellites marked NLOS, through
// --exclude_sats: no LiDAR or file marks): none, each satellite the observation file
// tracks (of the run's constellations) alone, and the set the LiDAR marked
// NLOS at any epoch together. Rows sorted by the mean 3D error
// (skygraph_experiment --exclusion_sweep; docs/simulator.md).
#pragma once

#include <string>
#include <vector>

#include "apps/run_summary.h"
#include "apps/solve_config.h"
#include "core/sat_id.h"

namespace skygraph {

struct ExclusionRow {
  std::string excluded;       // "none", "G12", "lidar: G12 G16 C42"
  std::vector<SatId> sats;    // what was excluded
  ModeSummary mode;
};

struct ExclusionSweepOptions {
  std::string mode = "wls_esf_ne";     // the mode run per row: an NLOS-excluding one (SolveModeNames())
  std::vector<SatId> lidar_set;        // the LiDAR-marked satellites (empty: no such row)
  ProgressOptions progress;            // a bar over the rows
  std::string Validate() const;        // "" when valid
};

// Every satellite the observation file of base tracks, of base's constellations, sorted.
Result<std::vector<SatId>> SatellitesSeen(const SolveConfig& base);
// The satellites with an "nlos" row in an nlos.csv, sorted.
Result<std::vector<SatId>> NlosMarkedSatellites(const std::string& nlos_csv);

// base's inputs, truth and options; its modes, outputs, NLOS marks and
// exclusions are replaced per row. Rows sorted by mean 3D error (rows
// without truth last, by name).
Result<std::vector<ExclusionRow>> RunExclusionSweep(const SolveConfig& base, const ExclusionSweepOptions& options);

// exclusion.csv: excluded,sats,epochs,solved,availability,truth_solved,mean_3d_m,std_3d_m,rms_3d_m,p95_3d_m,
// pct_below_15m,pct_below_30m,pct_above_40m (errors in metres; pct of truth_solved).
Status WriteExclusionCsv(const std::string& path, const std::vector<ExclusionRow>& rows);
// The same as a table for stdout and table3.txt.
std::string FormatExclusionTable(const std::vector<ExclusionRow>& rows);

}  // namespace skygraph
