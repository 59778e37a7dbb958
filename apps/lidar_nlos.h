// LiDAR NLOS marks for the solve pipeline (issue 3): for each GNSS epoch, the
// scan nearest in time (within half a scan period) is run through the bus
// detector once (cached), its buses are put into the antenna's ENU frame with
// the rig (rig.flags: --antenna_in_lidar_m, --static_heading_deg; pose.csv:
// roll/pitch/heading), and every satellite whose geometry is current gets a
// line-of-sight state and a reason (perception/skyplot.h).
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "apps/log_reader.h"
#include "core/gps_time.h"
#include "core/measurement.h"
#include "core/status.h"
#include "perception/bus_detector.h"
#include "perception/skyplot.h"

namespace skygraph {

struct LidarNlosOptions {
  std::string method = "geometric";  // NLOS decision: "paper" (Algorithm 2) or "geometric" (ray vs box)
  double match_tolerance_s = 0.05;   // a scan serves the epoch within this time, seconds (half a 10 Hz period)
  double pose_max_gap_s = 1.0;       // pose.csv rows are interpolated across gaps up to this, seconds
  perception::DetectorOptions detector;  // detection pipeline defaults (docs/perception.md)
  perception::LosOptions los;            // thresholds; its method is set from `method`
  // Overrides of rig.flags (a command-line flag wins over the flag file).
  std::optional<Eigen::Vector3d> antenna_in_lidar_m;  // metres, LiDAR frame
  std::optional<double> static_heading_deg;           // degrees clockwise from north
  std::string Validate() const;  // "" when valid
};

// lidar/index.csv: gps_week,gps_tow_s,file (file relative to lidar/).
struct LidarScanEntry {
  GpsTime time;
  std::string path;  // resolved
  int line = 0;      // of index.csv (for messages)
};
Result<std::vector<LidarScanEntry>> ReadLidarIndex(const std::string& path);

// rig.flags (gflags flag file). Unknown flags are ignored (other tools' flags).
struct RigFlags {
  std::optional<Eigen::Vector3d> antenna_in_lidar_m;
  std::optional<double> static_heading_deg;
  std::string lidar_model;
};
Result<RigFlags> ReadRigFlags(const std::string& path);

// pose.csv: gps_week,gps_tow_s,roll_deg,pitch_deg,heading_deg.
struct PoseRow {
  GpsTime time;
  perception::RigAttitude attitude;  // radians
};
Result<std::vector<PoseRow>> ReadPoseCsv(const std::string& path);

// What the last Mark() saw (for skyplots and reports).
struct LidarEpochReport {
  GpsTime time;
  int scan = -1;               // index in scans(), -1 when no scan matched
  double scan_offset_s = 0.0;  // scan time - epoch time
  perception::RigAttitude attitude;
  std::vector<perception::Box3> buses_enu;     // extended buses, antenna ENU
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
  // Returns false when no scan is within the tolerance (states stay as they are).
  Result<bool> Mark(MeasurementSet* set, std::vector<LosMark>* marks_out);

  // Detections of one scan of the index, computed once and cached.
  Result<const perception::DetectionResult*> Detections(size_t scan_index);
  // Nearest scan to t within the tolerance, or -1.
  int MatchScan(GpsTime t) const;
  // Attitude at t: pose.csv (interpolated), else the static heading.
  Result<perception::RigAttitude> AttitudeAt(GpsTime t) const;

  const std::vector<LidarScanEntry>& scans() const { return scans_; }
  const LidarEpochReport& last() const { return last_; }
  const LidarNlosOptions& options() const { return options_; }
  const Eigen::Vector3d& antenna_in_lidar_m() const { return antenna_in_lidar_m_; }
  int scans_detected() const { return static_cast<int>(cache_.size()); }
  const std::string& index_path() const { return index_path_; }
  size_t last_points_dropped() const { return last_points_dropped_; }  // by the reader of the last scan read

 private:
  explicit LidarNlosMarker(const LidarNlosOptions& options);
  LidarNlosOptions options_;
  perception::BusDetector detector_;
  perception::LosClassifier classifier_;
  std::vector<LidarScanEntry> scans_;
  std::string index_path_;
  size_t last_points_dropped_ = 0;
  std::vector<PoseRow> poses_;
  Eigen::Vector3d antenna_in_lidar_m_ = Eigen::Vector3d::Zero();
  std::optional<double> static_heading_rad_;
  std::map<size_t, perception::DetectionResult> cache_;
  LidarEpochReport last_;
};

}  // namespace skygraph
