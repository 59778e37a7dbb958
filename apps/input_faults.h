// The faults of a solve run's input beyond what the readers count
// (RinexObsStats, RinexNavStats): epochs out of time order, receiver clock
// jumps, satellites that cannot be modelled, epochs with fewer than four
// modelled satellites, LiDAR scans that cannot be used. One named count per
// kind (summary.json "faults", docs/skygraph_solve.md; the catalogue is in
// docs/robustness.md) and the first messages, "file:line: what".
#pragma once

#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/measurement.h"

namespace skygraph {

struct InputFaults {
  int epochs_out_of_order = 0;            // epochs at or before the previous epoch's time (duplicated, backwards): skipped
  int receiver_clock_jumps = 0;           // epoch-to-epoch steps of every pseudorange alike of more than kClockJumpS
  int satellites_no_ephemeris = 0;        // satellite-epochs (each counted once per epoch)
  int satellites_unhealthy = 0;
  int satellites_ephemeris_too_old = 0;   // the nearest ephemeris is outside its fit interval
  int satellites_bad_value = 0;           // pseudorange outside 1e6-6e7 m, or a satellite state not finite
  int satellites_without_cn0 = 0;         // modelled satellites without C/N0 (weighted as the weighting model says)
  int epochs_below_4_satellites = 0;      // epochs with fewer than 4 modelled satellites
  int lidar_scans_unreadable = 0;         // lidar/index.csv rows whose scan cannot be read (missing, empty, malformed)
  int lidar_epochs_without_attitude = 0;  // epochs a scan served but pose.csv (across a gap) and rig.flags give no heading
  int lidar_scans_unused = 0;             // scans of the index that served no epoch (none within the tolerance)
  int lidar_points_dropped = 0;           // points with a NaN or infinite coordinate, over the scans that served an epoch
  int epochs_without_truth = 0;           // epochs read that the truth does not cover (with a truth)
  std::vector<std::string> messages;      // the first kMaxMessages, "file:line: ..."
  static constexpr size_t kMaxMessages = 50;
  static constexpr double kClockJumpS = 1.0e-4;  // a step of c * 0.1 ms (30 km) or more is a jump, seconds

  void Message(const std::string& message);
};

// The epoch-by-epoch checks of RunSolve.
class InputChecks {
 public:
  explicit InputChecks(std::string obs_path) : obs_path_(std::move(obs_path)) {}
  // False when the epoch is not after the previous accepted one (counted; skip it).
  bool InOrder(const ObsEpoch& epoch);
  // Counts the satellites of an accepted epoch that cannot be modelled and
  // looks for a receiver clock jump against the previous accepted epoch.
  void Count(const MeasurementSet& set);
  InputFaults& faults() { return faults_; }
  const InputFaults& faults() const { return faults_; }

 private:
  std::string Where(int line) const { return obs_path_ + ":" + std::to_string(line) + ": "; }
  std::string obs_path_;
  InputFaults faults_;
  std::optional<GpsTime> last_time_;
  MeasurementSet last_;  // the previous accepted epoch (for the clock jump)
  std::set<std::string> reported_;  // satellite and rejection pairs already in a message
};

}  // namespace skygraph
