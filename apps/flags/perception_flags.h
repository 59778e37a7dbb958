// Flags of the perception modules (one group per options struct; the
// detection steps of docs/perception.md in pipeline order, then the NLOS
// decision). Every program that detects buses registers all of them:
// skygraph_solve, skygraph_detect, skygraph_experiment (issue 8 part 2);
// config/perception.flags documents the defaults.
#pragma once

#include <vector>

#include "apps/flags/flag_group.h"
#include "perception/bus_detector.h"
#include "perception/skyplot.h"
#include "perception/tracker.h"

namespace skygraph::flags {

const FlagGroup<perception::CropOptions>& CropFlags();
const FlagGroup<perception::GroundOptions>& GroundFlags();
const FlagGroup<perception::ClusterOptions>& ClusterFlags();
const FlagGroup<perception::BoxFitOptions>& BoxFitFlags();
const FlagGroup<perception::VisibilityOptions>& VisibilityFlags();
const FlagGroup<perception::FaceMergeOptions>& FaceMergeFlags();
const FlagGroup<perception::BusClassOptions>& BusClassFlags();
const FlagGroup<perception::BusSize>& BusSizeFlags();
// DetectorOptions' own fields (voxel grid, clusterer, ground under a box).
const FlagGroup<perception::DetectorOptions>& DetectorFlags();
// LosOptions: Algorithm 2's thresholds and the geometric margin; the method
// is the LiDAR marks' (lidar_nlos_flags.h), SNR_threshold is --snr_threshold_dbhz.
const FlagGroup<perception::LosOptions>& LosFlags();
// The bus tracker of the LiDAR marks (apps/lidar_nlos.h LidarNlosOptions::tracker).
const FlagGroup<perception::TrackerOptions>& TrackerFlags();

Result<perception::CropOptions> CropOptionsFromFlags();
Result<perception::GroundOptions> GroundOptionsFromFlags();
Result<perception::ClusterOptions> ClusterOptionsFromFlags();
Result<perception::BoxFitOptions> BoxFitOptionsFromFlags();
Result<perception::BusClassOptions> BusClassOptionsFromFlags();
Result<perception::BusSize> BusSizeFromFlags();
// The whole detector: its own flags and every step's.
Result<perception::DetectorOptions> DetectorOptionsFromFlags();
Result<perception::LosOptions> LosOptionsFromFlags();
Result<perception::TrackerOptions> TrackerOptionsFromFlags();

// The detector's groups, in pipeline order.
std::vector<const FlagGroupBase*> DetectorFlagGroups();

}  // namespace skygraph::flags
