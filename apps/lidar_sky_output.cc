#include "apps/lidar_sky_output.h"

#include <cmath>

#include "core/constants.h"

namespace skygraph {
namespace {

void WriteBox(std::FILE* f, const std::string& scan, const char* cls, const perception::OrientedBox& b, int points,
              int extended) {
  std::fprintf(f, "%s,%s,%.3f,%.3f,%.3f,%.4f,%.3f,%.3f,%.3f,%d,%d\n", scan.c_str(), cls, b.center_m.x(), b.center_m.y(),
               b.center_m.z(), b.yaw_rad, b.length_m, b.width_m, b.height_m, points, extended);
}

}  // namespace

void WriteBoxRows(std::FILE* f, const std::string& scan, const perception::DetectionResult& r) {
  const auto cls = [](const perception::Detection& d) { return d.bus ? "bus" : d.possible ? "possible" : "other"; };
  for (const perception::Detection& d : r.detections) WriteBox(f, scan, cls(d), d.box, d.points, 0);
  for (const perception::Detection& d : r.detections) {
    if (d.bus || d.possible) WriteBox(f, scan, cls(d), d.extended, d.points, 1);
  }
}

Result<std::unique_ptr<LidarSkyOutput>> LidarSkyOutput::Open(const std::string& dir) {
  std::unique_ptr<LidarSkyOutput> out(new LidarSkyOutput());
  const struct {
    std::unique_ptr<OutputFile>* file;
    const char* name;
    const char* header;
  } files[] = {
      {&out->sky_, "/skyplot.csv", "gps_week,gps_tow_s,scan,sat,azimuth_deg,elevation_deg,cn0_dbhz,state\n"},
      {&out->edges_, "/bus_edges.csv", "gps_week,gps_tow_s,scan,bus,azimuth_deg,elevation_deg\n"},
      {&out->boxes_, "/boxes.csv", kBoxesCsvHeader},
      {&out->epoch_buses_, "/epoch_buses.csv", kEpochBusesCsvHeader},
  };
  for (const auto& f : files) {
    auto file = OutputFile::Open(dir + f.name);
    if (!file.ok()) return file.status();
    *f.file = std::move(file.value());
    std::fputs(f.header, (*f.file)->get());
  }
  return out;
}

void LidarSkyOutput::Write(const LidarEpochReport& e, const std::string& scan,
                           const perception::DetectionResult& detections, const Eigen::Vector3d& antenna_in_lidar_m) {
  const int week = e.time.week();
  const double tow = e.time.tow_s();
  for (size_t i = 0; i < e.sats.size(); ++i) {
    const perception::SatDirection& s = e.sats[i];
    std::fprintf(sky_->get(), "%d,%.3f,%s,%s,%.3f,%.3f,", week, tow, scan.c_str(), s.sat.ToString().c_str(),
                 s.azel.azimuth_rad * kRadToDeg, s.azel.elevation_rad * kRadToDeg);
    if (std::isfinite(s.cn0_dbhz)) std::fprintf(sky_->get(), "%.1f", s.cn0_dbhz);
    std::fprintf(sky_->get(), ",%s\n", i < e.los.size() ? LosStateName(e.los[i].state) : "unknown");
  }
  for (size_t b = 0; b < e.edges.size(); ++b) {
    for (const AzEl& p : e.edges[b].top) {
      std::fprintf(edges_->get(), "%d,%.3f,%s,%zu,%.3f,%.3f\n", week, tow, scan.c_str(), b,
                   p.azimuth_rad * kRadToDeg, p.elevation_rad * kRadToDeg);
    }
  }
  if (scans_written_.insert(scan).second) WriteBoxRows(boxes_->get(), scan, detections);
  const Eigen::Matrix3d R_enu_lidar = perception::RotationEnuFromLidar(e.attitude);
  const auto row = [&](const perception::Box3& enu, const char* kind, int track) {
    const perception::OrientedBox b = perception::BoxFromEnu(enu, antenna_in_lidar_m, R_enu_lidar);
    std::fprintf(epoch_buses_->get(), "%d,%.3f,%s,%s,%d,%.3f,%.3f,%.3f,%.4f,%.3f,%.3f,%.3f\n", week, tow, scan.c_str(), kind,
                 track, b.center_m.x(), b.center_m.y(), b.center_m.z(), b.yaw_rad, b.length_m, b.width_m, b.height_m);
  };
  for (size_t b = 0; b < e.buses_enu.size(); ++b) {
    if (b >= e.track_ids.size()) {
      row(e.buses_enu[b], "scan", -1);
    } else {
      const int id = e.track_ids[b];
      row(e.buses_enu[b], id >= kBackwardTrackId ? "backward" : "tracked", id >= kBackwardTrackId ? id - kBackwardTrackId : id);
    }
  }
  for (const perception::Box3& p : e.possible_enu) row(p, "possible", -1);
}

Status LidarSkyOutput::Close() {
  for (auto* f : {&sky_, &edges_, &boxes_, &epoch_buses_}) {
    const Status st = (*f)->Close();
    if (!st.ok()) return st;
  }
  return Status::Ok();
}

}  // namespace skygraph
