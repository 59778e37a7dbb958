// A recording -> a log (../shared/docs/log_format.md, docs/log_format.md):
// ROS 1 bags (LiDAR scans, a truth track, a pose/heading topic) with the
// RINEX files that come with them, or a u-blox .ubx file converted by
// RTKLIB's convbin. docs/skygraph_import.md describes the flags, topics,
// times and what is written.
//
// Times: ROS stamps are UTC (POSIX); they become GPST with one offset
// GPST - UTC, taken from --utc_to_gpst_s, else from the LEAP SECONDS line
// of the navigation header, else from the built-in leap second table at the
// first stamp. NovAtel messages carry GPS week and milliseconds of their
// own, used as they are.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/gps_time.h"
#include "core/status.h"

namespace skygraph::import {

struct ImportOptions {
  std::vector<std::string> bags;      // ROS 1 bag files, in any order
  std::string out_dir;                // the log directory to write (absent or empty)
  std::string obs;                    // RINEX observation file (plain or .gz), copied to gnss/obs.rnx
  std::vector<std::string> nav;       // RINEX navigation files, copied into gnss/
  std::string ubx;                    // u-blox raw file (RXM-RAWX, RXM-SFRBX) converted with convbin instead of obs
  std::string convbin = "convbin";    // RTKLIB's converter (Debian rtklib), looked up on PATH
  std::string lidar_topic = "/velodyne_points";  // sensor_msgs/PointCloud2 topic ("" : no scans)
  std::string truth_topic;            // INSPVAX, BESTPOS, NavSatFix or NavPVT topic ("" : no truth.csv)
  std::string pose_topic;             // INSPVAX, Odometry or PoseStamped topic ("" : no pose.csv)
  std::optional<int> utc_to_gpst_s;   // GPST - UTC, seconds; unset: navigation header, else the table
  std::string lidar_stamp = "end";    // what header.stamp of a scan marks: start | middle | end of the turn
  double lidar_rate_hz = 10.0;        // turns per second, for scans without per-point time, Hz
  std::optional<Eigen::Vector3d> antenna_in_lidar_m;  // antenna phase centre in the LiDAR frame, metres
  std::string antenna_calibration;    // a file with T_lidar_antenna (4x4 or 3x4), instead of antenna_in_lidar_m
  std::optional<std::array<double, 6>> ego_box_m;   // xmin,ymin,zmin,xmax,ymax,zmax in the LiDAR frame, metres
  std::optional<double> static_heading_deg;          // heading when there is no pose topic, degrees from north
  std::optional<double> lidar_height_m;              // LiDAR optical centre above the ground, metres
  std::string lidar_model;            // free text for rig.flags ("" : none)

  // "" when valid; else what is wrong (a usage error).
  std::string Validate() const;
};

struct TopicReport {
  std::string topic, datatype;
  size_t messages = 0;   // read from the bags
  size_t written = 0;    // rows or scans written
  size_t skipped = 0;    // messages without a valid fix (NavSatFix no fix, NavPVT not gnssFixOK), or empty scans
  std::string time_source;  // "header.stamp (UTC)", "NovAtel GPS week/ms (GPST)", ...
};

struct ImportReport {
  int utc_to_gpst_s = 0;
  std::string leap_source;           // "--utc_to_gpst_s", "<nav file> LEAP SECONDS", "leap second table at <date>"
  std::optional<int> table_leap_s;   // the table's value at the first stamp, when a bag was read
  TopicReport lidar, truth, pose;
  size_t points_written = 0;
  size_t points_nonfinite_dropped = 0;  // NaN/Inf coordinates or times, over all scans
  std::string lidar_time_field;         // "time", "t", "time (absolute)" or "" (none)
  std::optional<GpsTime> first_scan, last_scan;
  std::vector<std::string> gnss_files;  // written into gnss/
  std::vector<std::string> warnings;
};

// True when dir exists and holds anything (Import refuses to write there).
bool LogDirInUse(const std::string& dir);

// Writes the log. An error names the file, bag, topic and message index.
Result<ImportReport> Import(const ImportOptions& options);

// GPST - UTC from the LEAP SECONDS lines of navigation headers (a BeiDou
// file's value is BDT - UTC: 14 s are added); nullopt when no header has one;
// an error when two files disagree.
Result<std::optional<int>> LeapSecondsFromNavHeaders(const std::vector<std::string>& nav_files, std::string* source);

// The antenna position in the LiDAR frame from a calibration file holding
// T_lidar_antenna, 12 or 16 numbers row-major (separators: blanks, commas,
// brackets, semicolons; '#' starts a comment): the translation column.
Result<Eigen::Vector3d> ReadAntennaCalibration(const std::string& path);

// Roll, pitch and heading of the log (rig.h: R_enu_vehicle = Rz(90 - heading)
// Ry(-pitch) Rx(roll)) from a unit quaternion rotating the vehicle frame (x
// forward, y left, z up, REP 103) into an east-north-up frame.
struct Attitude {
  double roll_deg = 0.0, pitch_deg = 0.0, heading_deg = 0.0;
};
Attitude AttitudeFromEnuQuaternion(double w, double x, double y, double z);

}  // namespace skygraph::import
