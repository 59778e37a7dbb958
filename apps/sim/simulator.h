// The simulator: a scenario -> a log directory in the layout of
// ../shared/docs/log_format.md (gnss/obs.rnx, gnss/nav.rnx, lidar/index.csv
// + PCD scans, rig.flags, pose.csv, truth.csv, blocked.csv), plus sim/ with
// the effective scenario and the per-signal truth (sim/signals.csv).
// docs/simulator.md describes every error term.
#pragma once

#include <string>

#include <Eigen/Core>

#include "apps/sim/scenario.h"
#include "core/ephemeris.h"
#include "core/status.h"

namespace skygraph::sim {

struct SimulationReport {
  int epochs = 0;
  int scans = 0;
  int satellite_epochs = 0;        // observations written
  int los = 0;                     // direct signals
  int multipath = 0;               // direct signals with a reflection (below the multipath elevation)
  int nlos_building = 0;           // building-blocked, received reflected
  int nlos_bus = 0;                // bus-blocked, received reflected (rows of blocked.csv)
  int nlos_vehicle = 0;            // blocked by another vehicle, received reflected
  int absent = 0;                  // blocked and no reflection, or too weak to track
  double mean_nlos_bus_excess_m = 0.0;
  double max_nlos_excess_m = 0.0;
  double time_s = 0.0;
  std::string Summary() const;     // one line
};

// Writes the log into out_dir (created). The same options give the same
// bytes. A family (--family) is drawn first (DrawScenario): sim/scenario.flags
// holds the drawn scene.
Result<SimulationReport> SimulateLog(const ScenarioOptions& options, const std::string& out_dir);

}  // namespace skygraph::sim
