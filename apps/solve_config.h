// What one solve run does (RunSolve, apps/solve_pipeline.h): the inputs, the
// modes, every module's options, the NLOS marks and the outputs. A
// default-constructed config has skygraph_solve's defaults and needs only
// the observation and navigation files.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "apps/lidar_nlos.h"
#include "core/measurement.h"
#include "core/sat_id.h"
#include "core/snapshot_solver.h"
#include "core/solution_io.h"
#include "factors/graph_options.h"

namespace skygraph {

struct SolveConfig {
  std::string obs_path;
  std::vector<std::string> nav_paths;
  std::vector<std::string> modes{"ls", "ls_esf", "wls_esf", "wls_esf_ne"};  // SolveModeNames() (apps/solve_mode.h)
  MeasurementOptions measurement;
  SnapshotOptions snapshot;            // mode is set per run; weighting applies to wls_* modes
  GraphOptions graph;                  // fgo/window modes; masks and weighting are taken from `snapshot`,
                                       // nlos_exclusion is set by the *_ne modes
  std::vector<SatId> exclude_sats;     // marked NLOS ("manual") at every epoch
  std::string nlos_file;               // per-epoch marks (nlos.csv layout), "" none
  std::string log_dir;                 // the log (../shared/docs/log_format.md), "" when --obs/--nav given;
                                       // its blocked.csv scores the NLOS marks
  std::string nlos_method;             // "" none, "paper" or "geometric": marks from the log's lidar/
  LidarNlosOptions lidar;              // perception options of those marks (method is set from nlos_method)
  double nlos_time_tolerance_s = 0.05; // a mark applies to the epoch within this time, seconds
  std::shared_ptr<const Truth> truth;  // nullptr: no errors computed
  double truth_max_gap_s = 1.5;        // interpolate truth across gaps up to this, seconds
  std::string out_dir;                 // "" writes nothing
  std::vector<std::string> formats{"pos", "csv"};  // the files of every mode: OutputFormats() names
                                                   // (apps/solution_output.h); --sat_csv adds "sats"
  PosFormat pos_format = PosFormat::kXyz;
  int max_epochs = 0;                  // 0: all
  std::vector<std::string> settings;   // effective settings, written in the .pos headers
  std::string Validate() const;        // "" when valid
};

}  // namespace skygraph
