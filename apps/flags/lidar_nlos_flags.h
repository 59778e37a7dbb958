// Flags of the LiDAR NLOS marks (apps/lidar_nlos.h LidarNlosOptions): whether
// a log's scans mark the satellites (--nlos_method), the scan-to-epoch match
// and the rig overrides. The detector and decision options come from the
// perception groups (perception_flags.h).
#pragma once

#include <string>
#include <vector>

#include "apps/flags/flag_group.h"
#include "apps/lidar_nlos.h"

namespace skygraph::flags {

// The LiDAR marks as the programs take them.
struct LidarMarkOptions {
  // auto: LidarNlosOptions' method (geometric) when the log has lidar/, else
  // none; none; paper (Algorithm 2); geometric (ray vs extended bus box).
  std::string nlos_method = "auto";
  LidarNlosOptions marker;  // marker.method: nlos_method when that names a method
};

const FlagGroup<LidarMarkOptions>& LidarMarkFlags();

// Every flag of the marks: this group's, the detector's and the decision's.
// Algorithm 2's SNR_threshold is Table I's, the same as eq. (8)'s T
// (--snr_threshold_dbhz, snapshot_flags.h): pass it here.
Result<LidarMarkOptions> LidarMarkOptionsFromFlags(double snr_threshold_dbhz);

// The LiDAR marks' groups: this one, the decision, then the detector's.
std::vector<const FlagGroupBase*> LidarMarkFlagGroups();

}  // namespace skygraph::flags
