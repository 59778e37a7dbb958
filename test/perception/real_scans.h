// Named fixtures of the three real scans of ../shared/data/lidar (MANIFEST.md)
// and their labels, for the perception tests and the benchmark.
#pragma once

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace skygraph::testing {

struct RealScan {
  const char* name;
  const char* pcd;     // relative to the shared data dir
  const char* labels;
  int points;          // in the file
  const char* lidar_model;  // perception/sensor_model.h
  // The car's footprint in the scan's frame, as its rig.flags would give it
  // (--ego_box_m=xmin,ymin,zmin,xmax,ymax,zmax); all zero: none (no roof returns).
  float ego_box_m[6];
};

inline const std::vector<RealScan>& RealScans() {
  static const std::vector<RealScan> scans = {
      // Two VLP-32C in the ego frame (origin at the rear axle): no return of the car itself.
      {"av2_bus", "lidar/av2_adcf7d18_bus/315973157959879000.pcd", "lidar/av2_adcf7d18_bus/315973157959879000.labels.csv",
       100660, "VLP-32C", {0, 0, 0, 0, 0, 0}},
      // HDL-32E on the roof of a Renault Zoe (x right, y forward): ~9,000 roof returns within
      // x -0.62..0.64, y -1.12..1.81, z -0.92..0; the car is 1.73 m wide.
      {"nuscenes_hdl32e", "lidar/nuscenes_demo_hdl32e/LIDAR_TOP_1532402927647951.pcd",
       "lidar/nuscenes_demo_hdl32e/LIDAR_TOP_1532402927647951.labels.csv", 34688, "HDL-32E",
       {-0.95f, -2.4f, -2.0f, 0.95f, 1.95f, 0.05f}},
      // HDL-64E, camera-frustum crop: nothing within 3 m.
      {"kitti_000008", "lidar/kitti_000008_reduced/000008.pcd", "lidar/kitti_000008_reduced/000008.labels.csv", 17238,
       "HDL-64E", {0, 0, 0, 0, 0, 0}},
  };
  return scans;
}

// The detector options a user would give for that scan's rig: its sensor model and footprint.
template <typename DetectorOptions>
DetectorOptions OptionsFor(const RealScan& s, DetectorOptions options = DetectorOptions()) {
  options.lidar_model = s.lidar_model;
  bool any = false;
  for (float v : s.ego_box_m) any = any || v != 0.0f;
  if (any) {
    typename decltype(options.crop.ego_box)::value_type box;
    for (int i = 0; i < 3; ++i) {
      box.min_m[i] = s.ego_box_m[i];
      box.max_m[i] = s.ego_box_m[i + 3];
    }
    options.crop.ego_box = box;
  }
  return options;
}

struct Label {
  std::string cls;
  double cx = 0, cy = 0, cz = 0, length = 0, width = 0, height = 0, yaw = 0;
  int points = 0;
};

// class,cx,cy,cz,length,width,height,yaw,num_pts_in_box_recount,num_pts_dataset
inline std::vector<Label> ReadLabels(const std::string& path) {
  std::vector<Label> out;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    Label l;
    std::string f;
    std::getline(ss, l.cls, ',');
    double* v[] = {&l.cx, &l.cy, &l.cz, &l.length, &l.width, &l.height, &l.yaw};
    for (double* x : v) {
      std::getline(ss, f, ',');
      *x = std::stod(f);
    }
    std::getline(ss, f, ',');
    l.points = std::stoi(f);
    out.push_back(l);
  }
  return out;
}

}  // namespace skygraph::testing
