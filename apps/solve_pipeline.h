// The solve run behind skygraph_solve (and, later, the experiment runner):
// stream the observation file, build each epoch's measurement set once,
// set line-of-sight marks, solve it with every requested mode, write the
// per-mode outputs and accumulate the statistics of summary.json.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "apps/lidar_nlos.h"
#include "apps/log_reader.h"
#include "apps/nlos_score.h"
#include "core/measurement.h"
#include "core/rinex_nav.h"
#include "core/rinex_obs.h"
#include "core/snapshot_solver.h"
#include "core/solution_io.h"
#include "factors/graph_options.h"
#include "factors/graph_solver.h"

namespace skygraph {

struct SolveConfig {
  std::string obs_path;
  std::vector<std::string> nav_paths;
  std::vector<std::string> modes{"wls_esf"};  // names: ls, ls_esf, wls_esf, wls_esf_ne, fgo, fgo_ne, window, window_ne
  MeasurementOptions measurement;
  ObsCodePriority obs_codes;           // signals read from the observation file (second: dual-frequency ionosphere)
  SnapshotOptions snapshot;            // mode is set per run; weighting applies to wls_* modes
  GraphOptions graph;                  // fgo/window modes; masks and weighting are taken from `snapshot`,
                                       // nlos_exclusion is set by the *_ne modes
  std::vector<SatId> exclude_sats;     // marked NLOS ("manual") at every epoch
  std::string nlos_file;               // per-epoch marks (nlos.csv layout), "" none
  std::string log_dir;                 // the log (../shared/docs/log_format.md), "" when --obs/--nav given;
                                       // its blocked.csv scores the NLOS marks
  std::string nlos_method;             // "" none, "paper" or "geometric": marks from the log's lidar/
  LidarNlosOptions lidar;              // perception options of those marks (method is set from nlos_method)
  double nlos_time_tolerance_s = 0.05; // a mark applies to the epoch within this time
  std::shared_ptr<const Truth> truth;  // nullptr: no errors computed
  double truth_max_gap_s = 1.5;        // interpolate truth across gaps up to this
  std::string out_dir;                 // "" writes nothing
  PosFormat pos_format = PosFormat::kXyz;
  bool write_sat_csv = false;          // <mode>_sats.csv, one row per satellite and epoch
  int max_epochs = 0;                  // 0: all
  std::vector<std::string> settings;   // effective settings, written in the headers
  std::string Validate() const;
};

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
  bool graph = false;             // a factor-graph mode: tdcp is filled
  TdcpStats tdcp;                 // carrier-phase pairs and cycle slips (summary.json "tdcp")
};

struct RunSummary {
  std::vector<ModeSummary> modes;
  RinexObsStats obs_stats;
  RinexNavStats nav_stats;
  int epochs = 0;
  int nlos_marks_applied = 0;     // satellite-epochs marked NLOS before solving
  int nlos_marks_unmatched = 0;   // marks whose satellite was not tracked at that epoch
  int lidar_epochs = 0;           // epochs that a LiDAR scan served (nlos_method set)
  int lidar_scans_detected = 0;   // scans run through the detector
  bool has_nlos_score = false;    // the log has blocked.csv
  NlosScore nlos;                 // marks vs blocked.csv (summary.json "nlos")
  bool has_truth = false;
  // Ionosphere coefficients (summary.json input.iono_source, ...): where the
  // GPS and BeiDou Klobuchar coefficients came from (ReadRinexNavFiles).
  IonoSource iono_source = IonoSource::kNone;
  std::string iono_file;
  IonoSource bds_iono_source = IonoSource::kNone;
  int dual_iono_restarts = 0;     // --iono=auto: smoothing restarted after a jump of the dual-frequency delay
  double read_time_s = 0.0;
  double total_time_s = 0.0;
};

Result<RunSummary> RunSolve(const SolveConfig& config);

// summary.json ({"modes": {...}} as docs/skygraph_solve.md describes).
Status WriteSummaryJson(const std::string& path, const RunSummary& summary);
// The one-screen table of the summary.
std::string FormatSummaryTable(const RunSummary& summary);

}  // namespace skygraph
