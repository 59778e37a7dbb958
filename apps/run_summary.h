// The statistics of a solve run: per mode (availability, errors against the
// truth, the paper's Table II columns), the input counts and the NLOS score;
// summary.json (written with nlohmann-json; docs/skygraph_solve.md lists
// every key and its unit) and the one-screen table.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/input_faults.h"
#include "apps/nlos_score.h"
#include "core/rinex_nav.h"
#include "core/rinex_obs.h"
#include "core/solution_io.h"
#include "core/status.h"
#include "factors/graph_solver.h"

namespace skygraph {

struct ModeSummary {
  std::string name;
  int epochs = 0;
  int solved = 0;
  double availability = 0.0;
  // Over epochs with truth.
  int truth_epochs = 0;
  int truth_solved = 0;
  ErrorStats error_3d_m;
  ErrorStats error_h_m;
  double pct_3d_below_15m = 0.0;  // of solved epochs with truth
  double pct_3d_below_30m = 0.0;
  double pct_3d_above_40m = 0.0;
  double time_s = 0.0;            // solver time of this mode
  std::optional<int> prior_resets;  // graph modes: the window's marginal prior dropped as inconsistent
  std::optional<TdcpStats> tdcp;  // graph modes: carrier-phase pairs and cycle slips (summary.json "tdcp")
};

struct RunSummary {
  std::vector<ModeSummary> modes;
  RinexObsStats obs_stats;
  RinexNavStats nav_stats;
  int epochs = 0;
  int nlos_marks_applied = 0;     // satellite-epochs marked NLOS before solving
  int nlos_marks_possible_bus = 0;  // of those, by a possible bus of the LiDAR and a weak C/N0
  int nlos_marks_near_boundary = 0;  // of nlos_marks_applied, near a bus's boundary by a weak C/N0 (--nlos_near_boundary_by_signal)
  int nlos_possible_kept_by_pseudorange = 0;  // weak behind a possible bus or near a boundary, but not late: kept LOS
  int nlos_possible_untested = 0;   // of the C/N0 rule's marks: no fix of the others to test the pseudorange
  int nlos_possible_strong_late = 0;  // of the possible marks: strong signals by their late pseudorange alone
  int nlos_marks_unmatched = 0;   // marks whose satellite was not tracked at that epoch
  int lidar_epochs = 0;           // epochs that a LiDAR scan served (nlos_method set)
  int lidar_scans_detected = 0;   // scans run through the detector
  bool has_nlos_score = false;    // the log has blocked.csv
  NlosScore nlos;                 // marks vs blocked.csv (summary.json "nlos")
  InputFaults faults;             // summary.json "faults"
  bool has_truth = false;
  // Ionosphere coefficients (summary.json input.iono_source, ...): where the
  // GPS and BeiDou Klobuchar coefficients came from (ReadRinexNavFiles).
  IonoSource iono_source = IonoSource::kNone;
  std::string iono_file;
  IonoSource bds_iono_source = IonoSource::kNone;
  int dual_iono_restarts = 0;     // --iono=auto: smoothing restarted after a jump of the dual-frequency delay
  double read_time_s = 0.0;
  double total_time_s = 0.0;
  // A run stopped by bad data (exit status 1): its message (summary.json
  // "status": "failed", "error"); empty for a run that ended normally.
  std::string error;
};

// summary.json's object: "status" ("ok" or "failed", then "error"), "modes", "input", "faults",
// "nlos" (with blocked.csv), "time_s".
nlohmann::ordered_json SummaryJson(const RunSummary& summary);
// Writes SummaryJson, with "settings" (the effective flags,
// flags::SettingsJson) when settings is not null.
Status WriteSummaryJson(const std::string& path, const RunSummary& summary,
                        const nlohmann::ordered_json& settings = nullptr);
// Writes any JSON document (2-space indent, newline at the end).
Status WriteJsonFile(const std::string& path, const nlohmann::ordered_json& json);
// The one-screen table of the summary.
std::string FormatSummaryTable(const RunSummary& summary);

}  // namespace skygraph
