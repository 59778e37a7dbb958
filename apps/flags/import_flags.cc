#include "apps/flags/import_flags.h"

#include <cmath>

namespace skygraph::flags {

const FlagGroup<import::ImportOptions>& ImportFlags() {
  using O = import::ImportOptions;
  static const FlagGroup<O> group(
      "import", "skygraph_import: the recording and the log (docs/skygraph_import.md)",
      {
          Field("bag", "ROS 1 bag file(s), comma-separated", &O::bags),
          Field("out", "log directory to write (must be absent or empty)", &O::out_dir),
          Field("obs", "RINEX observation file that comes with the bag (plain or .gz): gnss/obs.rnx", &O::obs),
          Field("nav", "RINEX navigation file(s), comma-separated: gnss/nav.rnx (one) or gnss/<name> (several)",
                &O::nav),
          Field("ubx", "u-blox raw file (RXM-RAWX, RXM-SFRBX) converted with RTKLIB's convbin instead of --obs",
                &O::ubx),
          Field("convbin", "RTKLIB's convbin (Debian package rtklib)", &O::convbin),
          Field("lidar_topic", "sensor_msgs/PointCloud2 topic ('' : no scans)", &O::lidar_topic),
          Field("truth_topic",
                "truth track: novatel_msgs/INSPVAX, novatel_msgs/BESTPOS, sensor_msgs/NavSatFix or ublox_msgs/NavPVT",
                &O::truth_topic),
          Field("pose_topic", "attitude/heading: novatel_msgs/INSPVAX, nav_msgs/Odometry or geometry_msgs/PoseStamped",
                &O::pose_topic),
          Custom<O, std::string>(
              "utc_to_gpst_s",
              "GPST - UTC in seconds for the ROS stamps ('' : the navigation header's LEAP SECONDS, else the leap "
              "second table)",
              [](const O& o) { return o.utc_to_gpst_s ? std::to_string(*o.utc_to_gpst_s) : std::string(); },
              [](const std::string& text, O* o) {
                if (text.empty()) {
                  o->utc_to_gpst_s.reset();
                  return Status::Ok();
                }
                auto v = ParseNumberList("utc_to_gpst_s", text, 1);
                if (!v.ok()) return v.status();
                if (v.value()[0] != std::round(v.value()[0]) || std::abs(v.value()[0]) > 1000) {
                  return Status::Error("--utc_to_gpst_s must be a whole number of seconds");
                }
                o->utc_to_gpst_s = static_cast<int>(v.value()[0]);
                return Status::Ok();
              }),
          Field("lidar_stamp",
                "what a scan's header.stamp marks: start, middle or end of the turn (velodyne_driver: end; Ouster: "
                "start)",
                &O::lidar_stamp),
          Field("lidar_rate_hz", "turns per second (scans without per-point time), Hz", &O::lidar_rate_hz),
          Optional("antenna_in_lidar_m", "antenna phase centre in the LiDAR frame x,y,z, metres",
                   &O::antenna_in_lidar_m),
          Field("antenna_calibration",
                "file with T_lidar_antenna (3x4 or 4x4, row-major) instead of --antenna_in_lidar_m",
                &O::antenna_calibration),
          Optional("ego_box_m",
                   "the vehicle's own footprint xmin,ymin,zmin,xmax,ymax,zmax in the LiDAR frame, metres (rig.flags)",
                   &O::ego_box_m),
          Optional("static_heading_deg",
                   "heading when there is no pose topic, degrees clockwise from north (rig.flags)",
                   &O::static_heading_deg),
          Optional("lidar_height_m", "LiDAR optical centre above the ground, metres (rig.flags)", &O::lidar_height_m),
          Field("lidar_model", "free text for rig.flags, e.g. HDL-32E", &O::lidar_model),
      });
  return group;
}

}  // namespace skygraph::flags
