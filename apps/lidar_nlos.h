// LiDAR NLOS marks for the solve pipeline (issues 3 and 8): for each GNSS
// epoch, the log's scans are run through the bus detector (each once,
// cached), deskewed with the rig's motion when they are raw, their buses
// are put into the antenna's ENU frame at the epoch's time with the rig
// (rig.flags: --antenna_in_lidar_m, --ego_box_m, --lidar_model, the LiDAR's
// turn; pose.csv: roll/pitch/heading; else the course of the caller's
// velocity, else --static_heading_deg), optionally tracked over the scans,
// and every satellite whose geometry is current gets a line-of-sight state
// and a reason (perception/skyplot.h). docs/perception.md, steps 10-11.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "apps/log_reader.h"
#include "core/consistency.h"
#include "core/gps_time.h"
#include "core/measurement.h"
#include "core/rinex_nav.h"
#include "core/snapshot_solver.h"
#include "core/status.h"
#include "perception/bus_detector.h"
#include "perception/deskew.h"
#include "perception/skyplot.h"
#include "perception/tracker.h"

namespace skygraph {

struct LidarNlosOptions {
  std::string method = "geometric";  // NLOS decision: "paper" (Algorithm 2) or "geometric" (ray vs box)
  double match_tolerance_s = 0.05;   // a scan serves the epoch within this time, seconds (half a 10 Hz period)
  double pose_max_gap_s = 1.0;       // pose.csv rows are interpolated across gaps up to this, seconds
  // Detection pipeline defaults (docs/perception.md). detector.lidar_model,
  // detector.crop.ego_box and detector.ground.expected_z0_m, when set,
  // override rig.flags (--lidar_model, --ego_box_m, --lidar_height_m).
  perception::DetectorOptions detector;
  perception::LosOptions los;            // thresholds; its method is set from `method`
  // Overrides of rig.flags (a command-line flag wins over the flag file).
  std::optional<Eigen::Vector3d> antenna_in_lidar_m;  // metres, LiDAR frame
  std::optional<double> static_heading_deg;           // degrees clockwise from north
  // Moving scenes (docs/perception.md, step 10).
  bool deskew = true;                    // deskew raw scans (per-point time, or from the rig's turn) with the rig's motion
  bool track = true;                     // track buses over every scan up to the epoch (perception/tracker.h); false: the nearest scan only
  perception::TrackerOptions tracker;
  double look_face_margin_m = 0.7;       // a return this close to a predicted bus's face is the bus (tracking), metres
  double look_through_inset_m = 1.0;     // a return behind a predicted bus is seen through only past the box inset by this, metres (perception/tracker.h LookInto)
  double course_min_speed_mps = 2.0;     // without pose.csv the heading is the course of the velocity above this speed, m/s
  // Fixed-lag smoothing (docs/perception.md, step 10): an epoch's buses are
  // also tracked backwards from the scans up to this long after it (those
  // whose motion is observed: the caller observes epochs this far ahead).
  // 0: the scans up to the epoch only, as a real-time receiver has them.
  double track_lag_s = 6.0;
  int track_lag_min_detections = 3;  // a track of the backward pass counts once detected in this many scans
  // The fix of the other satellites that a possible bus's candidates are
  // tested against (los.possible.pseudorange_check; core/consistency.h).
  ConsistencyOptions consistency;
  std::string Validate() const;  // "" when valid
};

// lidar/index.csv: gps_week,gps_tow_s,file (file relative to lidar/).
struct LidarScanEntry {
  GpsTime time;
  std::string path;  // resolved
  int line = 0;      // of index.csv (for messages)
};
Result<std::vector<LidarScanEntry>> ReadLidarIndex(const std::string& path);

// rig.flags (gflags flag file, docs/log_format.md). Unknown flags are
// ignored (other tools' flags); a known flag with a bad value is an error
// naming the line.
struct RigFlags {
  std::optional<Eigen::Vector3d> antenna_in_lidar_m;
  std::optional<double> static_heading_deg;
  std::string lidar_model;
  std::optional<perception::AxisBox> ego_box_m;     // --ego_box_m=xmin,ymin,zmin,xmax,ymax,zmax
  std::optional<double> lidar_height_m;             // the ground's z0 prior (GroundOptions::expected_z0_m = -H)
  std::optional<perception::LidarTurn> lidar_turn;  // when --lidar_rate_hz is given (with --lidar_rotation, --lidar_scan_start_azimuth_deg)
};
Result<RigFlags> ReadRigFlags(const std::string& path);

// pose.csv: gps_week,gps_tow_s,roll_deg,pitch_deg,heading_deg.
struct PoseRow {
  GpsTime time;
  perception::RigAttitude attitude;  // radians
};
Result<std::vector<PoseRow>> ReadPoseCsv(const std::string& path);

// The rig's motion at an epoch, as the caller's GNSS solution gives it.
struct RigMotion {
  std::optional<Eigen::Vector3d> position_ecef_m;  // the antenna
  std::optional<Eigen::Vector3d> velocity_ecef_mps;
};
// The antenna's velocity from the epoch's Dopplers at a known position: least
// squares for the velocity and one clock drift over the satellites above
// 10 deg with current geometry; the worst residual is dropped while it
// exceeds 1 m/s (reflected signals). nullopt with fewer than 5 left.
std::optional<Eigen::Vector3d> DopplerVelocity(const MeasurementSet& set, const Eigen::Vector3d& position_ecef_m);
// {position, DopplerVelocity}: what the call sites hand to Mark.
RigMotion MotionFromSet(const MeasurementSet& set, const Eigen::Vector3d& position_ecef_m);

// Added to the ids of the backward pass's tracks (LidarEpochReport::track_ids).
inline constexpr int kBackwardTrackId = 1000000;

// What the last Mark() saw (for skyplots and reports).
struct LidarEpochReport {
  GpsTime time;
  int scan = -1;               // index in scans(), -1 when no scan matched
  double scan_offset_s = 0.0;  // scan time - epoch time
  perception::RigAttitude attitude;
  std::string heading_source;                  // "pose.csv", "course", "held course", "static"
  std::vector<perception::Box3> buses_enu;     // extended buses at the epoch's time, antenna ENU
  std::vector<perception::Box3> possible_enu;  // possible buses of the epoch's scan (bus_classifier.h), antenna ENU
  std::vector<int> track_ids;                  // per bus when tracking (>= kBackwardTrackId: a track of the backward pass)
  std::vector<perception::SkyplotEdge> edges;  // their top edges in the skyplot
  std::vector<perception::SatDirection> sats;
  std::vector<LineOfSight> los;                // per sats entry
};

class LidarNlosMarker {
 public:
  // Reads lidar/index.csv, rig.flags and pose.csv of the log. Errors name the
  // missing or bad file.
  static Result<std::unique_ptr<LidarNlosMarker>> Open(const LogPaths& log, const LidarNlosOptions& options);

  // Sets m.los for every measurement of *set whose geometry is current
  // (Modelled() and range_m > 0, i.e. after UpdateGeometry / a solve) and
  // appends one LosMark per marked measurement to *marks_out (may be null).
  // motion: the rig's position and velocity at the epoch (for deskewing,
  // tracking and the heading without pose.csv); none: a static rig.
  // Returns false when no scan is within the tolerance, or the heading is
  // not known yet (states stay as they are; both are counted).
  Result<bool> Mark(MeasurementSet* set, std::vector<LosMark>* marks_out, const RigMotion& motion = RigMotion()) {
    Observe(set->time, motion);
    return MarkObserved(set, marks_out);
  }
  // The same in two steps, for a caller that observes epochs ahead of the
  // one it marks (options.track_lag_s): Observe every epoch in time order,
  // then Mark each (in time order, at most track_lag_s behind the last
  // observed one; the scans after the epoch whose motion is observed are
  // tracked backwards to it). set (may be null): the epoch's measurements
  // with current geometry; their C/N0 goes into the direct-signal profile
  // of the possible buses now, so that an epoch is judged with the C/N0 of
  // every epoch observed, up to the lag after it.
  void Observe(GpsTime t, const RigMotion& motion, const MeasurementSet* set = nullptr);
  Result<bool> MarkObserved(MeasurementSet* set, std::vector<LosMark>* marks_out);

  // Detections of one scan of the index (deskewed with the motion of the
  // epoch that used it, if any), computed once and cached.
  Result<const perception::DetectionResult*> Detections(size_t scan_index);
  // Nearest scan to t within the tolerance, or -1.
  int MatchScan(GpsTime t) const;
  // Attitude at t: pose.csv (interpolated), else the course of the
  // velocity (held while stopped), else the static heading.
  // source (optional): "pose.csv", "course", "held course" or "static".
  Result<perception::RigAttitude> AttitudeAt(GpsTime t, std::string* source = nullptr) const;

  const std::vector<LidarScanEntry>& scans() const { return scans_; }
  const LidarEpochReport& last() const { return last_; }
  const LidarNlosOptions& options() const { return options_; }
  // The fixed lag in use (0 without tracking), and whether an observed
  // epoch can be marked now that `newest` is observed.
  double lag_s() const { return options_.track ? options_.track_lag_s : 0.0; }
  bool Due(GpsTime epoch, GpsTime newest) const { return newest - epoch >= lag_s() - 1e-6; }
  const Eigen::Vector3d& antenna_in_lidar_m() const { return antenna_in_lidar_m_; }
  const perception::DetectorOptions& detector_options() const { return detector_.options(); }
  int scans_detected() const { return static_cast<int>(cache_.size()); }
  bool IsDetected(size_t scan_index) const { return cache_.count(scan_index) > 0; }
  // Reads scan i of the index into a one-scan slot (read again only after
  // another scan took the slot). Errors name the file.
  Result<const perception::Scan*> ReadScanAt(size_t scan_index);
  // Points with a NaN or infinite coordinate dropped from scan i by its reader (0 until it is read).
  size_t points_dropped(size_t scan_index) const;
  const std::string& index_path() const { return index_path_; }
  int epochs_without_heading() const { return epochs_without_heading_; }
  // Satellite-epochs marked NLOS by a possible bus (and its weak C/N0, and
  // its late pseudorange where tested) so far.
  int possible_marks() const { return possible_marks_; }
  // Satellite-epochs near a bus's boundary marked NLOS by their weak C/N0
  // (and late pseudorange where tested; LosOptions::near_boundary_by_signal).
  int near_boundary_marks() const { return near_boundary_marks_; }
  // The pseudorange residuals of the satellites the C/N0 rule marks (behind
  // a possible bus, or near a boundary; LosOptions::possible.pseudorange_check): given the epoch's set,
  // its states written (the candidates NLOS), and the candidates' indices
  // into set.meas, one residual per candidate against the fix of the others
  // (core/consistency.h), NaN where it cannot be had; the suspects' indices
  // (LOS satellites a possible bus's box blocks, not candidates) are left out
  // of that fix where it can be had without them. Without a source set, the
  // C/N0 decides alone.
  // With suspect_residuals, also the suspects' residuals against the fix
  // without them all (NaN where it cannot be had), for
  // LosOptions::possible.strong_min_excess_m; else the suspects' are NaN.
  struct Residuals {
    std::vector<double> candidates, suspects;  // in the order given
    std::vector<bool> circular;  // per candidate: not tested, its constellation in the fix all suspects
  };
  using ResidualSource = std::function<Residuals(const MeasurementSet&, const std::vector<size_t>& candidates,
                                                 const std::vector<size_t>& suspects, bool suspect_residuals)>;
  void SetResidualSource(ResidualSource source) { residuals_ = std::move(source); }
  // Of the satellite-epochs the C/N0 rule marked: kept LOS as their
  // pseudorange was not late; not tested (no residual).
  int kept_by_pseudorange() const { return kept_by_pseudorange_; }
  int possible_untested() const { return possible_untested_; }
  // Of the possible marks, those of strong signals by their pseudorange alone
  // (LosOptions::possible.strong_min_excess_m).
  int strong_late_marks() const { return strong_late_marks_; }
  // Notes about the rig (an unknown --lidar_model, ...), for the programs to print.
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  explicit LidarNlosMarker(const LidarNlosOptions& options, const perception::DetectorOptions& detector);
  // The rig's motion at an observed epoch: velocity (ENU), the antenna's
  // world position (dead-reckoned), the course while moving.
  struct MotionSample {
    GpsTime time;
    Eigen::Vector3d world_m = Eigen::Vector3d::Zero();
    Eigen::Vector3d velocity_enu_mps = Eigen::Vector3d::Zero();
    std::optional<double> course_rad;  // last course of a moving rig
    double course_rate_radps = 0.0;
    bool moving = false;
  };
  // The sample that covers t: the first observed at or after t, else the
  // last; nullptr before any.
  const MotionSample* SampleFor(GpsTime t) const;
  perception::ScanMotion MotionAt(GpsTime t, const perception::RigAttitude& attitude) const;
  Eigen::Vector3d WorldAntennaAt(GpsTime t) const;
  Result<const perception::DetectionResult*> Detect(size_t scan_index, bool with_motion);
  // Scan i into *tracker at tracker time t_tracker (time_sign -1: a tracker
  // run backwards in time). False when the scan has no attitude or cannot be read.
  bool UpdateTrackerWithScan(size_t scan_index, double t_tracker, double time_sign, perception::BusTracker* tracker);
  Result<bool> TrackScans(GpsTime t);
  // The buses of a backward pass over the observed scans after t, at t (world frame).
  std::vector<perception::Box3> BackwardBoxes(GpsTime t, std::vector<int>* ids);
  // The extended boxes of scan's buses (possible: of its possible buses) in
  // the antenna's ENU frame at t, each moved by the rig's motion since its
  // points were seen; fallback: the attitude when the scan's time has none.
  Result<std::vector<perception::Box3>> ScanBoxesAt(size_t scan, GpsTime t, const perception::RigAttitude& fallback,
                                                    bool possible);
  const perception::Points* ScanPoints(size_t scan_index);  // deskewed when it was, cached around the epoch
  // The C/N0 of the set's satellites with current geometry into the possible
  // buses' profile, once per epoch (Observe or MarkObserved, whichever is first).
  void Profile(const MeasurementSet& set);

  LidarNlosOptions options_;
  perception::BusDetector detector_;
  perception::LosClassifier classifier_;
  perception::Cn0Profile cn0_profile_;  // every C/N0 marked so far, by elevation (possible buses)
  perception::BusTracker tracker_;
  std::vector<LidarScanEntry> scans_;
  std::string index_path_;
  perception::Scan slot_;  // the last scan read (ReadScanAt)
  size_t slot_index_ = static_cast<size_t>(-1);
  std::map<size_t, size_t> points_dropped_;  // per scan read
  std::vector<PoseRow> poses_;
  Eigen::Vector3d antenna_in_lidar_m_ = Eigen::Vector3d::Zero();
  std::optional<double> static_heading_rad_;
  std::optional<perception::LidarTurn> turn_;
  std::map<size_t, perception::DetectionResult> cache_;
  std::map<size_t, perception::Points> points_;  // the points (deskewed) of the scans Detect read, around the epoch
  LidarEpochReport last_;
  std::vector<std::string> warnings_;
  int epochs_without_heading_ = 0;
  int possible_marks_ = 0;
  int near_boundary_marks_ = 0;
  int kept_by_pseudorange_ = 0;
  int possible_untested_ = 0;
  int strong_late_marks_ = 0;
  ResidualSource residuals_;
  std::optional<GpsTime> profiled_until_;  // the last epoch whose C/N0 is in cn0_profile_
  // Motion: ENU at the first known position; one sample per observed epoch.
  std::optional<Eigen::Vector3d> origin_ecef_m_;
  Eigen::Matrix3d R_enu_ecef_ = Eigen::Matrix3d::Identity();
  std::vector<MotionSample> motion_;
  size_t next_track_scan_ = 0;
  double scan_period_s_ = 0.1;
};

// The residual source of the call sites (LidarNlosMarker::SetResidualSource):
// each candidate against the wls_esf_ne fix of the others, with snapshot's
// masks and weighting, iterated from start() (core/consistency.h); NaN
// where it cannot be had. nav must outlive the source.
LidarNlosMarker::ResidualSource ResidualsAgainstOthers(const NavData* nav, const MeasurementOptions& measurement,
                                                       const SnapshotOptions& snapshot,
                                                       const ConsistencyOptions& consistency,
                                                       std::function<Eigen::Vector3d()> start);

}  // namespace skygraph
