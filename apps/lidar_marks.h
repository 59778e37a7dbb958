// The NLOS marks of the log's LiDAR in the solve pipeline (paper sections
// III-IV): the satellites' directions from the antenna, then
// LidarNlosMarker (the nearest scan's buses, Algorithm 1 and eq. (1)-(3),
// extended as in Fig. 2, projected into the skyplot, Algorithm 2 or the
// exact ray test), and one nlos.csv row per mark.
#pragma once

#include <memory>
#include <set>
#include <vector>

#include <Eigen/Core>

#include "apps/input_faults.h"
#include "apps/lidar_nlos.h"
#include "apps/lidar_sky_output.h"
#include "apps/log_reader.h"
#include "apps/solve_config.h"
#include "core/file_util.h"
#include "core/rinex_nav.h"
#include "core/snapshot_solver.h"

namespace skygraph {

class LidarMarks {
 public:
  // nullptr when config.nlos_method is "" (no LiDAR marks). start_ecef_m:
  // the observation header's approximate position (zero when absent).
  static Result<std::unique_ptr<LidarMarks>> Open(const SolveConfig& config, const LogPaths& log,
                                                  const NavData& nav, const Eigen::Vector3d& start_ecef_m);
  // The rig's motion at *set's epoch for the marker (its geometry is set
  // from the antenna position first: the Doppler velocity needs it). An
  // epoch without a position yet (no fix so far and no header position) gets
  // its own snapshot solve, or is not observed. Every epoch is observed, in
  // time order, before it is marked; with --lidar_track_lag_s the caller
  // observes that far ahead of the epoch it marks.
  void Observe(MeasurementSet* set);
  // Marks the satellites of *set (its geometry is set from the antenna
  // position first; no position yet: no marks). A scan that
  // cannot be read (missing, empty, malformed) or an epoch without attitude
  // (a gap in pose.csv, no static heading) leaves the epoch unmarked, counted
  // in *faults with a message naming the index row; so are the points a
  // scan's reader dropped.
  Status Mark(MeasurementSet* set, InputFaults* faults);
  // Counts the scans of the index that served no epoch (at the end of the run).
  void CountUnused(InputFaults* faults) const;
  // The sky of the next epoch is seen from this fix (kept when it is not one).
  void SeeFrom(const Eigen::Vector3d& fix_ecef_m);
  Status Close();  // nlos.csv, skyplot.csv, bus_edges.csv, boxes.csv

  bool Due(GpsTime epoch, GpsTime newest) const { return marker_->Due(epoch, newest); }  // LidarNlosMarker::Due
  int applied() const { return applied_; }             // satellite-epochs marked NLOS
  int epochs_served() const { return epochs_served_; }  // epochs a scan served
  int possible_applied() const { return marker_->possible_marks(); }  // of applied(): by a possible bus
  int near_boundary_applied() const { return marker_->near_boundary_marks(); }  // of applied(): near a boundary, by the signal
  // Satellite-epochs with a weak C/N0 behind a possible bus or near a
  // boundary kept LOS as their pseudorange was not late, and those not
  // tested (no fix of the others).
  int kept_by_pseudorange() const { return marker_->kept_by_pseudorange(); }
  int possible_untested() const { return marker_->possible_untested(); }
  int strong_late_marks() const { return marker_->strong_late_marks(); }
  int scans_detected() const { return marker_->scans_detected(); }

 private:
  LidarMarks(std::unique_ptr<LidarNlosMarker> marker, const SolveConfig& config, const NavData& nav,
             const Eigen::Vector3d& start_ecef_m);

  std::unique_ptr<LidarNlosMarker> marker_;
  std::unique_ptr<OutputFile> csv_;  // nlos.csv, when the run writes outputs
  std::unique_ptr<LidarSkyOutput> sky_;  // skyplot.csv, bus_edges.csv, boxes.csv (idem)
  const NavData* nav_;
  MeasurementOptions measurement_;
  SnapshotSolver geometry_solver_;   // default options: a first fix when there is none
  Eigen::Vector3d position_;         // where the skyplot is seen from
  std::vector<LosMark> marks_;       // reused
  std::set<int> unreadable_;         // scans whose reader failed (not retried)
  std::set<int> served_;             // scans that served an epoch
  int applied_ = 0;
  int epochs_served_ = 0;
};

}  // namespace skygraph
