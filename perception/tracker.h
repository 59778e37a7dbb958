// Bus tracks over scans (issue 8, "moving scenes"): a bus seen in earlier
// scans is kept while it is partly hidden, every scan between two GNSS
// epochs is used (a 10 Hz LiDAR against a 1 Hz receiver), and each bus is
// predicted to the epoch's time.
//
// Frame: a fixed local level frame (x east, y north, z up, metres) chosen by
// the caller (apps/lidar_nlos.h puts the buses there with the rig's pose).
// Times: seconds from an origin chosen by the caller.
//
// Per track a constant-velocity Kalman filter on the footprint centre,
// state (x, y, vx, vy):
//   predict  x' = F x, P' = F P F^T + Q,  F = [I dt I; 0 I],
//            Q = q [dt^3/3 I, dt^2/2 I; dt^2/2 I, dt I],  q = accel_sigma^2
//   update   z = the extended box's centre, H = [I 0], R = the detection's
//            covariance: position_sigma^2 across the bus, plus (extension/2)^2
//            along it (an extended box's centre is only as good as the
//            guess of the unseen part).
//   heading  (along_heading) v <- u u^T v with u the box's long axis, and
//            the velocity block of P <- u u^T P_vv u u^T
//            + lateral_speed_sigma^2 (I - u u^T), its cross terms with the
//            position <- P_xv u u^T: a bus moves along its length.
// Association: a detection can update a track when its centre is within
// gate_m of the track's predicted centre; pairs are assigned globally
// nearest first. Unassigned detections start tracks. A possible bus
// (possible_updates) can update a confirmed track that no bus updates, but
// is not counted as a detection and starts no track.
//
// A track not detected as a bus in a scan is looked at (the caller's
// RayEvidence of the scan's returns along the rays into its predicted box):
//   - returns well behind the box's near face (the sensor sees through
//     where the bus should be, at least min_through of the rays that reach
//     it and through_fraction of them; with LookInto's through_inset_m,
//     behind the box inset horizontally): the bus is not there, the track is dropped;
//   - returns at its face: the bus is there but no longer looks like one
//     (partly hidden, cut short): kept, for at most max_hidden_s after its
//     last detection; a confirmed track (detected in at least
//     face_confirm_hits scans) whose face is seen well (at least
//     face_min_points returns at it, and more of the rays that reach it end
//     there than through_fraction allows through) is kept up to face_keep_s
//     after its last detection, while that lasts (gaps up to max_unseen_s);
//   - no ray reaches it (hidden behind something nearer, the vehicle itself,
//     or out of the beams): kept on its prediction for at most max_unseen_s;
//     when the vehicle's own footprint (the crop's ego box) is what hides it
//     (at least half of its probe points are in the footprint's shadow), for
//     at most ego_hidden_keep_s after it was last seen or detected: a bus
//     beside a car whose LiDAR is on the front bumper stays behind the car's
//     body for as long as the two drive side by side.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "perception/point_cloud.h"
#include "perception/rig.h"
#include "perception/segmentation.h"

namespace skygraph::perception {

struct TrackerOptions {
  double gate_m = 3.0;                   // a detection this close to a predicted centre can update the track, metres
  double max_unseen_s = 1.0;             // a track that no ray reaches is kept on its prediction this long, seconds
  double max_hidden_s = 3.0;             // a track not detected as a bus is dropped this long after its last detection, seconds
  int min_through = 5;                   // rays seen through a predicted bus that drop it (at least) ...
  double through_fraction = 0.5;         // ... and this fraction of the rays that reach it
  double accel_sigma_mps2 = 2.0;         // white-noise acceleration of the constant-velocity model, m/s^2
  double position_sigma_m = 0.3;         // a detected centre's noise across the bus, metres
  double initial_speed_sigma_mps = 8.0;  // a new track's velocity uncertainty, m/s
  double max_speed_mps = 30.0;           // a track faster than this is reset to the detection, m/s
  double face_keep_s = 8.0;              // a confirmed track whose face is seen well is kept this long after its last detection, s
  int face_confirm_hits = 3;             // ... once detected in this many scans
  int face_min_points = 20;              // ... its face seen well: at least this many returns at it
  double ego_hidden_keep_s = 10.0;       // a track the vehicle's own body hides is kept this long after it was
                                         // last seen or detected, seconds (0: as any unseen track)
  // Buses do not move sideways: after each update a track's velocity is
  // projected on its box's long axis, and its velocity covariance across it
  // set to lateral_speed_sigma_mps^2 (a lane change, a turn). Off: the
  // constant-velocity model in x, y alone.
  bool along_heading = true;
  double lateral_speed_sigma_mps = 0.3;
  // A track not detected in a scan whose speed is below this is held at rest
  // (its velocity set to zero) until it is detected again: a parked bus's
  // velocity estimate is a few tenths of a m/s of its box's jitter, which a
  // bus held while hidden (behind the car's body) would otherwise drift by.
  // 0: off.
  double rest_speed_mps = 0.5;
  // Two buses cannot stand in one place: of two tracks whose footprints
  // overlap by at least this fraction of the smaller one's, the one detected
  // longer ago (then: with fewer detections) is dropped. A track whose box
  // jumped beyond the gate (its extension flipped, a face joined) starts
  // again beside its old self, which its bus's face then keeps "seen". 0: off.
  double max_overlap = 0.3;
  // A track detected within this many seconds of the time it is predicted
  // to is placed where that detection saw it (moved on by the track's
  // velocity), not at its filtered centre. The tracker's frame is the rig's
  // dead-reckoned one: an error of the rig's velocity makes every bus drift
  // in it, sideways too, which a filter whose velocity is along the bus
  // (along_heading) follows only with a lag (family seed 13077: 0.5-1.1 m
  // towards the sensor, 14 false marks). The filter then holds the buses a
  // scan does not detect. 0: always the filtered centre.
  double detection_place_s = 0.1;
  // A possible bus (BusMeasurement::possible: a face too short or too cut
  // to be called a bus alone) within gate_m of a confirmed track (detected
  // as a bus in at least face_confirm_hits scans) that no bus detection
  // updates in the scan updates that track as a detection would: the
  // filter, the placement, and its face counted as seen well (face_keep_s).
  // It is not a detection: it does not count in hits or renew last_bus_s,
  // and it starts no track. A bus that draws alongside a car whose LiDAR is
  // on the front bumper is cut by the car's own body at one end; a bus that
  // then stops while its track still moves on would be seen through and
  // dropped (family seed 15099: a stopped bus lost for 12 s, 33 missed
  // marks). false: possible buses do not touch the tracks.
  bool possible_updates = true;
  // ... and a track that a possible bus updated within max_unseen_s is
  // kept up to this long after its last detection, seconds.
  double possible_keep_s = 8.0;
  // The longest a track lives after its last detection, seconds.
  double LongestLife_s() const;
  std::string Validate() const;
};

// The fraction of the smaller footprint (the boxes' horizontal rectangles)
// that the other covers, sampled on a 21 x 7 grid over the smaller one.
double FootprintOverlap(const Box3& a, const Box3& b);

// What a scan's returns say about a predicted box: along the rays that
// enter it, returns in front of it (something nearer hides it), at its near
// face (the bus is there) or behind it (the sensor sees through it).
// And, given the vehicle's footprint, how many of the box's probe points
// (its 8 corners and its centre) the footprint hides from the sensor.
struct RayEvidence {
  int blocked = 0;
  int face = 0;
  int through = 0;
  int probes = 0;    // probe points tested against the footprint (0: no footprint)
  int shadowed = 0;  // ... whose segment from the sensor crosses it
};
// The evidence of a scan (points in the sensor's frame, the sensor at the
// origin) about a box in that frame; a return within face_margin_m of where
// its ray enters the box is at its face. ego: the vehicle's footprint in
// the same frame (none: a static rig). through_inset_m: a return beyond the
// face is seen through only when its ray also crosses the box inset by this
// much horizontally (each horizontal half extent less through_inset_m, to
// no less than half of it) and the return is beyond that inset box's entry
// by face_margin_m too; others are not counted. A predicted box a little
// off its bus (the bus stopped, the track still drifting) then does not
// take the rays past the bus's end, or its face a little behind the
// predicted one, for a bus that is gone.
RayEvidence LookInto(const Points& points, const Box3& box, double face_margin_m,
                     const std::optional<AxisBox>& ego = std::nullopt, double through_inset_m = 0.0);

// One bus detection of a scan, in the tracker's frame.
struct BusMeasurement {
  Box3 box;                 // the extended box
  double extension_m = 0.0; // how much of its length is extended beyond what is seen, metres
  double time_offset_s = 0.0;  // when it was seen, seconds from the scan's time (the mean time of its points)
  bool possible = false;       // a possible bus, not a bus (TrackerOptions::possible_updates)
};

struct Track {
  int id = 0;
  Eigen::Vector4d state = Eigen::Vector4d::Zero();  // x, y (m), vx, vy (m/s)
  Eigen::Matrix4d cov = Eigen::Matrix4d::Identity();
  double time_s = 0.0;      // of the state
  Box3 box;                 // the last detection's box, centred at the state
  double last_bus_s = 0.0;  // last detected as a bus
  double last_seen_s = 0.0; // last detected or supported
  double last_face_s = -1e300;  // last scan that saw its face well (not detected)
  double last_possible_s = -1e300;  // last updated by a possible bus
  int hits = 0;             // detections
  Box3 detected;            // the last detection's own box
  double detected_s = -1e300;  // ... and when it was seen (tracker time, the points' mean time)
};

class BusTracker {
 public:
  explicit BusTracker(const TrackerOptions& options) : options_(options) {}
  // One scan at time t_s (not before the previous one): its buses, and a
  // look at a predicted box (in the tracker's frame) for the tracks none of
  // them updates.
  using Look = std::function<RayEvidence(const Box3& predicted)>;
  void Update(double t_s, const std::vector<BusMeasurement>& buses, const Look& look);
  // Every track's box predicted to t_s (>= the last update), with its id
  // (from its last detection when within detection_place_s of t_s).
  std::vector<Box3> Predict(double t_s, std::vector<int>* ids = nullptr) const;
  const std::vector<Track>& tracks() const { return tracks_; }
  const TrackerOptions& options() const { return options_; }
  int tracks_started() const { return next_id_; }

 private:
  void PredictTrack(Track* t, double t_s) const;
  void AlongHeading(Track* t) const;  // options_.along_heading, after an update
  TrackerOptions options_;
  std::vector<Track> tracks_;
  int next_id_ = 0;
};

}  // namespace skygraph::perception
