// The Monte-Carlo experiment over the random scene family (issue 8,
// section 5; docs/simulator.md "The Monte-Carlo experiment"): for every seed
// of a range, the family draws a scene, the simulator writes its log, the
// solve run marks NLOS satellites from the log's LiDAR (RunSolve with
// nlos_method and a *_ne mode) and the detector's buses of every scan
// (LidarNlosMarker::Detections) are matched to the truth of sim/objects.csv.
// Scores are pooled over the scenes:
//   - NLOS precision and recall against blocked.csv with 95 % Wilson
//     intervals, overall and per category of the bus the satellite-epoch
//     belongs to (the bus that blocks it; for a satellite marked but not
//     blocked, the bus nearest to it in azimuth): the bus nearer than 3 m,
//     3-8 m, farther; static or moving; rig static or moving; occluded or
//     not; seen end-on or from the side. Categories come from the truth
//     (sim/objects.csv, sim/signals.csv, the scenario), never the detector;
//   - the detection rate of buses with enough visible points against their
//     distance, and the false buses.
// Outputs: DIR/summary.json (the single log's "nlos" keys plus the
// tables), DIR/montecarlo.csv (one row per scene), DIR/table.txt, and per
// scene DIR/scenes/seed_NNNN/{log,solve}.
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "apps/lidar_nlos.h"
#include "apps/solve_pipeline.h"
#include "core/status.h"

namespace skygraph {

struct MonteCarloOptions {
  std::string scenario;                  // the family's scenario file (config/scenarios/random_street.flags)
  std::vector<std::string> set;          // scenario overrides, "name=value" each (skygraph_experiment --set)
  uint64_t first_seed = 1;               // the scenes: one per seed in [first_seed, last_seed]
  uint64_t last_seed = 200;
  std::string out_dir;                   // created
  std::vector<std::string> modes{"wls_esf", "wls_esf_ne"};  // solve modes; one must use the NLOS marks (*_ne)
  std::string nlos_method = "geometric";  // perception's NLOS decision: paper | geometric
  // Every scene's solve run starts from this configuration (measurement,
  // snapshot and graph options, the LiDAR marks' detection and decision
  // options: skygraph_experiment's flags); inputs, outputs, modes, the NLOS
  // method and the systems (the scenario's) are set per scene.
  SolveConfig solve;
  bool reuse_logs = true;                // solve a scene's kept log again when it was drawn from the same flags
  bool keep_scans = false;               // keep each scene's lidar/*.pcd (~130 MB a scene) after scoring
  int min_visible_points = 200;          // detection is scored for buses with at least this many points in a scan
  double occluded_min_fraction = 0.1;    // a bus is "occluded" when at least this part of its silhouette is hidden
  // A bus "seen as a truck" in a scan: the part its points cover (sim/objects.csv
  // visible_length_m, visible_top_m) is no longer and no higher than the family's
  // largest distractor, a box truck (7.5 x 2.4 x 3.3 m body 0.3 m off the road;
  // bus_classifier.h allows trucks up to 8 m); else "seen beyond a truck".
  double truck_length_m = 8.0;
  double truck_top_m = 3.6;
  double match_distance_m = 2.0;         // a detected bus is that bus when its extended centre is this close ...
  double match_margin_m = 1.0;           // ... or its measured centre within its footprint grown by this, metres
  std::vector<double> distance_bins_m{0.0, 2.0, 3.0, 5.0, 8.0, 12.0, 20.0, 40.0, 70.0};  // detection rate bins, metres
  ProgressOptions progress;              // a bar over the scenes on stderr (the scenes' own runs draw none)
  std::string Validate() const;          // "" when valid
};

// k successes out of n with the 95 % Wilson score interval.
struct Proportion {
  int successes = 0;
  int trials = 0;
  double rate() const { return trials > 0 ? static_cast<double>(successes) / trials : 0.0; }
  double low() const;
  double high() const;
};

struct NlosCategory {
  std::string name;
  int true_positive = 0;   // marked and blocked
  int false_positive = 0;  // marked, not blocked
  int false_negative = 0;  // blocked, not marked
  Proportion precision() const { return {true_positive, true_positive + false_positive}; }
  Proportion recall() const { return {true_positive, true_positive + false_negative}; }
};

struct DetectionBin {
  std::string name;        // "0-2 m", or a category
  Proportion detected;     // scans x buses with >= min_visible_points, detected
};

struct SceneResult {
  uint64_t seed = 0;
  std::string name;        // random_street_<seed>
  std::string rig;         // tripod | parked_car | moving_car
  double lidar_height_m = 0.0;
  double rig_speed_mps = 0.0;
  int buses = 0;
  int scans = 0;
  int bus_scans = 0;       // bus x scan with >= min_visible_points
  int bus_scans_detected = 0;
  int false_buses = 0;
  int epoch_bus_checks = 0;  // served epoch x bus nearer than 8 m with >= min_visible_points in the epoch's scan
  int epoch_bus_held = 0;    // ... held by the NLOS decision (solve/epoch_buses.csv)
  int blocked = 0, marked = 0, true_positive = 0;  // satellite-epochs (the solve run's score)
  std::vector<double> mode_mean_3d_m;              // per mode, NaN when no epoch had truth
  double simulate_s = 0.0, solve_s = 0.0, detect_s = 0.0;
  bool reused_log = false;
};

struct MonteCarloSummary {
  std::vector<SceneResult> scenes;
  int nlos_marked = 0, nlos_blocked = 0, nlos_true_positive = 0, nlos_epochs = 0, lidar_epochs = 0;
  std::vector<NlosCategory> categories;  // "all" first
  std::vector<DetectionBin> by_distance;
  std::vector<DetectionBin> by_category;
  Proportion within_8m;                  // buses nearer than 8 m with >= min_visible_points
  int scans = 0;
  int false_buses = 0;                   // detected buses that are no true bus
  int blocked_unattributed = 0;          // blocked satellite-epochs whose bus has no row in objects.csv (counted in "all")
  // The false marks (marked, not blocked by a bus) by what the simulator
  // says of the signal (sim/signals.csv `state`: los, los_multipath,
  // nlos_building, nlos_vehicle, ...): a mark on a signal a building blocks
  // is false for the bus's precision but right for the position fix.
  std::map<std::string, int> false_marks_by_signal;
  // The marks on signals that are NLOS by anything (blocked by a bus, or a
  // false mark whose signal is nlos_*): the precision that the position
  // fix sees, beside the bus's (signal_precision).
  Proportion SignalPrecision() const;
  // ... and by the marker's reason in nlos.csv (numbers as N), with that
  // state: "bus N blocks the ray [nlos_building]", ...
  std::map<std::string, int> false_marks_by_reason;
  // The missed ones (blocked, not marked) by the marker's reason in
  // nlos.csv (numbers as N) and whether their bus had min_visible_points
  // returns in the epoch's scan: "clear of the buses [bus hidden]", ...
  std::map<std::string, int> missed_by_reason;
  int scans_not_removed = 0;             // scans that could not be deleted after scoring
  // The buses the NLOS decision held at each served epoch (solve/epoch_buses.csv:
  // tracked, backward and the scan's own, not the possible ones), matched to the
  // truth of the epoch's scan as the per-scan detections are: what the
  // tracking adds to the detector.
  Proportion epoch_within_8m;            // buses nearer than 8 m with >= min_visible_points in the scan, held
  std::vector<DetectionBin> epoch_by_category;
  Proportion epoch_hidden_within_8m;     // buses nearer than 8 m with fewer points (hidden), held
  int served_epochs = 0;                 // epochs a scan served (solve/skyplot.csv)
  int epoch_buses = 0;                   // held boxes over those epochs ...
  int epoch_false_buses = 0;             // ... on no true bus
  int epoch_buses_within_8m = 0, epoch_false_buses_within_8m = 0;  // the same, footprint within 8 m of the sensor
  // The buses within 8 m (>= min_visible_points) not held, by when the
  // scene's scans detected them as a bus ("never detected as a bus in the
  // scene", "detected only later than the lag after the epoch", ...) and
  // where the LiDAR is ("... [LiDAR bumper]").
  std::map<std::string, int> epoch_missed_by_history;
  // Why the buses within 8 m (with >= min_visible_points) were missed: the
  // detector's reason for the cluster that holds most of the bus (numbers as
  // N), counted over the bus-scans; and the evidence of the false buses.
  // Every miss and false bus is a row of DIR/scenes/seed_NNNN/misses.csv.
  std::map<std::string, int> miss_reasons;
  std::map<std::string, int> false_bus_evidence;
  std::vector<std::string> modes;
  std::vector<int> mode_epochs;          // solved epochs with truth, pooled
  std::vector<double> mode_mean_3d_m, mode_rms_3d_m;
  double simulate_s = 0.0, solve_s = 0.0, detect_s = 0.0, total_s = 0.0;
};

// Runs the experiment and writes its outputs (summary.json, montecarlo.csv,
// table.txt); progress lines go to *log (may be null).
Result<MonteCarloSummary> RunMonteCarlo(const MonteCarloOptions& options, std::FILE* log);

// The printed tables (what table.txt holds).
std::string FormatMonteCarloTables(const MonteCarloOptions& options, const MonteCarloSummary& summary);
// DIR/summary.json, DIR/montecarlo.csv, DIR/table.txt.
Status WriteMonteCarloOutputs(const MonteCarloOptions& options, const MonteCarloSummary& summary);

// "A-B" or "A" into a seed range; errors name the text.
Status ParseSeedRange(const std::string& text, uint64_t* first, uint64_t* last);

}  // namespace skygraph
