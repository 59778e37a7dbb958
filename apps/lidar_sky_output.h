// What the LiDAR marks saw, written beside nlos.csv so that a report can
// draw it without recomputing (docs/skygraph_solve.md, "outputs"):
//   skyplot.csv    gps_week,gps_tow_s,scan,sat,azimuth_deg,elevation_deg,cn0_dbhz,state
//                  every satellite of every epoch a scan served, from the antenna
//   bus_edges.csv  gps_week,gps_tow_s,scan,bus,azimuth_deg,elevation_deg
//                  each extended bus's top edge in that skyplot (paper Fig. 3 and 5)
//   boxes.csv      skygraph_detect's layout: every scan's measured boxes, then
//                  its buses' extended boxes, in the scan's frame, once a scan
//   epoch_buses.csv gps_week,gps_tow_s,scan,kind,track,cx,cy,cz,yaw_rad,length_m,width_m,height_m
//                  the buses the epoch's NLOS decision used (kind tracked,
//                  backward or scan) and its possible buses (kind possible),
//                  at the epoch's time, in the LiDAR frame of the epoch's scan
// (scan: the file name in lidar/).
#pragma once

#include <cstdio>
#include <memory>
#include <set>
#include <string>

#include "apps/lidar_nlos.h"
#include "core/file_util.h"
#include "perception/bus_detector.h"

namespace skygraph {

// boxes.csv (skygraph_detect and the solve's LiDAR marks write the same rows).
inline constexpr char kEpochBusesCsvHeader[] =
    "gps_week,gps_tow_s,scan,kind,track,cx,cy,cz,yaw_rad,length_m,width_m,height_m\n";
inline constexpr char kBoxesCsvHeader[] = "scan,class,cx,cy,cz,yaw_rad,length_m,width_m,height_m,points,extended\n";
void WriteBoxRows(std::FILE* f, const std::string& scan, const perception::DetectionResult& r);

class LidarSkyOutput {
 public:
  static Result<std::unique_ptr<LidarSkyOutput>> Open(const std::string& dir);
  // One served epoch (LidarNlosMarker::last()) and, the first time its scan
  // is seen, the scan's boxes.
  // antenna_in_lidar_m: the rig's lever arm (LidarNlosMarker::antenna_in_lidar_m),
  // to put the epoch's buses back in the LiDAR frame.
  void Write(const LidarEpochReport& epoch, const std::string& scan, const perception::DetectionResult& detections,
             const Eigen::Vector3d& antenna_in_lidar_m);
  Status Close();

 private:
  std::unique_ptr<OutputFile> sky_, edges_, boxes_, epoch_buses_;
  std::set<std::string> scans_written_;
};

}  // namespace skygraph
