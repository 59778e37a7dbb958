#include "apps/flags/lidar_nlos_flags.h"

#include "apps/flags/perception_flags.h"
#include "apps/flags/program.h"
#include "core/file_util.h"

namespace skygraph::flags {

const FlagGroup<LidarMarkOptions>& LidarMarkFlags() {
  using L = LidarMarkOptions;
  static const FlagGroup<L> group(
      "perception", "LiDAR NLOS marks (apps/lidar_nlos.h LidarNlosOptions)",
      {
          Choice("nlos_method",
                 "NLOS marks from the log's LiDAR: geometric (ray vs extended bus box), paper (Algorithm 2), none; "
                 "auto = geometric when the log has lidar/, else none",
                 std::vector<std::pair<std::string, std::string>>{
                     {"auto", "auto"}, {"geometric", "geometric"}, {"paper", "paper"}, {"none", "none"}},
                 &L::nlos_method),
          Field("lidar_match_tolerance_s", "a scan serves the GNSS epoch within this time, seconds", &L::marker,
                &LidarNlosOptions::match_tolerance_s),
          Optional("antenna_in_lidar_m", "override rig.flags: antenna phase centre in the LiDAR frame x,y,z, metres",
                   &L::marker, &LidarNlosOptions::antenna_in_lidar_m),
          Optional("static_heading_deg",
                   "override rig.flags: heading when pose.csv is absent, degrees clockwise from north", &L::marker,
                   &LidarNlosOptions::static_heading_deg),
          Field("lidar_deskew", "deskew raw scans (per-point time, or from the rig's turn) with the rig's motion",
                &L::marker, &LidarNlosOptions::deskew),
          Field("lidar_track",
                "track buses over every scan up to the epoch and predict them to it (false: the nearest scan only)",
                &L::marker, &LidarNlosOptions::track),
          Field("lidar_track_lag_s",
                "tracking: an epoch is marked once the epochs this long after it are read, its buses also tracked "
                "backwards from those scans (fixed-lag smoothing; 0: the scans up to the epoch only, as in real "
                "time), seconds",
                &L::marker, &LidarNlosOptions::track_lag_s),
          Field("lidar_track_lag_min_detections",
                "tracking: a track of the backward pass counts once it is detected as a bus in this many scans",
                &L::marker, &LidarNlosOptions::track_lag_min_detections),
          Field("lidar_look_face_margin_m", "tracking: a return this close to a predicted bus's face is the bus, metres",
                &L::marker, &LidarNlosOptions::look_face_margin_m),
          Field("lidar_look_through_inset_m",
                "tracking: a return behind a predicted bus is seen through only when its ray also crosses the box "
                "inset horizontally by this much (0: the whole box), metres",
                &L::marker, &LidarNlosOptions::look_through_inset_m),
          Field("nlos_possible_fault_sigmas",
                "possible bus: the fix of the others its candidates are tested against leaves out, the largest "
                "first, a satellite whose residual exceeds this many sigmas (while one more than the unknowns "
                "remain)",
                &L::marker, &LidarNlosOptions::consistency, &ConsistencyOptions::fault_sigmas),
          Field("nlos_possible_circular_untested",
                "possible bus: a candidate whose constellation's satellites in that fix are all behind the possible "
                "buses (their C/N0 not weak) is not tested, the C/N0 decides",
                &L::marker, &LidarNlosOptions::consistency, &ConsistencyOptions::circular_untested),
          Field("course_min_speed_mps",
                "without pose.csv the heading is the course of the solver's velocity above this speed (held below), "
                "m/s",
                &L::marker, &LidarNlosOptions::course_min_speed_mps),
      },
      {{"method", "nlos_method"}, {"match_tolerance_s", "lidar_match_tolerance_s"}});
  return group;
}

Result<LidarMarkOptions> LidarMarkOptionsFromFlags(double snr_threshold_dbhz) {
  LidarMarkOptions o;
  const Status st = LidarMarkFlags().Apply(&o);
  if (!st.ok()) return st;
  auto detector = DetectorOptionsFromFlags();
  if (!detector.ok()) return detector.status();
  auto los = LosOptionsFromFlags();
  if (!los.ok()) return los.status();
  o.marker.detector = detector.value();
  o.marker.los = los.value();
  auto tracker = TrackerOptionsFromFlags();
  if (!tracker.ok()) return tracker.status();
  o.marker.tracker = tracker.value();
  o.marker.los.paper.snr_threshold_dbhz = snr_threshold_dbhz;
  if (o.nlos_method == "paper" || o.nlos_method == "geometric") o.marker.method = o.nlos_method;
  const std::string invalid = o.marker.Validate();
  if (!invalid.empty()) return Result<LidarMarkOptions>::Error(invalid);
  return o;
}

std::vector<const FlagGroupBase*> LidarMarkFlagGroups() {
  return Concat({&LidarMarkFlags(), &TrackerFlags(), &LosFlags()}, DetectorFlagGroups());
}

}  // namespace skygraph::flags
