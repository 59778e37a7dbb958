// Step 2 of the pipeline (docs/perception.md): crop the car's own returns and
// far points, optional voxel down-sampling, and ground removal by a grid of
// lowest cells (no plane assumption, no per-scan tuning).
//
// Ground removal, in short: the ground height of the scan z0 is the mode of
// the heights of the points 2.5-25 m away (0.1 m bins); each horizontal cell
// (cell_m) keeps its lowest point not below z0 - floor; the local ground of a
// cell is the lowest of its 3x3 neighbourhood, capped at z0 + slope * range
// (so a cell whose ground is hidden under a car roof does not take the roof);
// a point is ground when it is within height_m of its local ground.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "perception/point_cloud.h"

namespace skygraph::perception {

// An axis-aligned box in the LiDAR frame.
struct AxisBox {
  Eigen::Vector3f min_m = Eigen::Vector3f::Zero();  // metres
  Eigen::Vector3f max_m = Eigen::Vector3f::Zero();  // metres
  bool Contains(const Eigen::Vector3f& p) const {
    return (p.array() >= min_m.array()).all() && (p.array() <= max_m.array()).all();
  }
  // Whether the segment from the origin (the sensor) to p crosses the box (slab test).
  bool SegmentCrosses(const Eigen::Vector3d& p) const;
};

struct CropOptions {
  // The vehicle's own returns: its footprint in the LiDAR frame (rig.flags
  // --ego_box_m, or the user's). None by default: a static rig has no
  // vehicle, and a fixed box would delete a bus beside a low sensor.
  std::optional<AxisBox> ego_box;
  // Points closer than this (3D range) are dropped: the sensor's blind
  // radius, metres. Unset: the sensor model's (perception/sensor_model.h;
  // BusDetector fills it from DetectorOptions::lidar_model).
  std::optional<float> blind_radius_m;
  float max_range_m = 60.0f;  // horizontal distance from the sensor beyond which points are dropped, metres
  float min_z_m = -10.0f;     // points below (noise, reflections) are dropped, metres in the LiDAR frame
  float max_z_m = 15.0f;      // points above are dropped, metres
  std::string Validate() const;
};

struct GroundOptions {
  float cell_m = 1.0f;           // horizontal cell of the lowest-point grid, metres
  float height_m = 0.25f;        // a point this close above its local ground is ground, metres
  float slope = 0.06f;           // the local ground may rise at most slope * range above z0 (dimensionless)
  float rise_m = 0.4f;           // ... plus this, metres
  float floor_m = 1.0f;          // points more than floor_m (+ slope * range) below z0 are noise for the ground grid
  float mode_min_range_m = 2.5f; // ring of points whose height histogram gives z0, metres
  float mode_max_range_m = 25.0f;
  // The ground's height in the LiDAR frame when the rig says it (rig.flags
  // --lidar_height_m H: -H). z0 is then the histogram's mode within
  // expected_window_m of it (the whole histogram when no point lies there).
  // In a crowded street the road the sensor sees can be fewer points than a
  // bus's side or a car's roof in one 0.1 m bin: a roof LiDAR 1.72 m high
  // between two buses 2.4 m and 4.5 m away (family seed 14111) put z0 1.1 m
  // above the road, took the bus's skirt for ground at its face and its
  // side for a wall ("closed under"), in all 200 scans. None: estimated
  // from the scan alone, as before.
  std::optional<double> expected_z0_m;
  float expected_window_m = 0.5f;
  std::string Validate() const;
};

// Removes the points within the blind radius, in the ego box, far points and
// points outside [min_z, max_z].
// index (optional): for each output point its index in `in`.
void Crop(const Points& in, const CropOptions& options, Points* out, std::vector<int>* index = nullptr);
// True when p is removed by the blind radius or the ego box (the sensor's
// own surroundings, as opposed to range and height).
inline bool InEgoCrop(const Eigen::Vector3f& p, const CropOptions& options) {
  if (options.blind_radius_m && p.squaredNorm() < *options.blind_radius_m * *options.blind_radius_m) return true;
  return options.ego_box && options.ego_box->Contains(p);
}

// Voxel-grid down-sampling: one point (the centroid) per occupied voxel of
// edge voxel_m, as pcl::VoxelGrid. Output order: by voxel. index
// (optional): per voxel the index in `in` of one of its points.
void VoxelDownsample(const Points& in, float voxel_m, Points* out, std::vector<int>* index = nullptr);

struct GroundModel {
  float z0_m = 0.0f;       // scan-wide ground height, LiDAR frame
  float cell_m = 1.0f;
  float range_m = 60.0f;   // half extent of the grid
  int cells = 0;           // per side
  std::vector<float> local_ground_m;  // per cell, the local ground height
  std::vector<float> lowest_m;        // per cell, its lowest point (not noise); +inf when the cell is empty
  // Ground height under (x, y); z0 outside the grid.
  float At(float x, float y) const;
  // The lowest observed point of the cells overlapping [x0, x1] x [y0, y1]:
  // the ground under an object whose own footprint hides the road (a bus
  // beside the car: the roof hides the near side, the bus its far side);
  // z0 when no cell there has a point.
  float LowestIn(float x0, float x1, float y0, float y1) const;
};

// Splits points into non-ground (*objects) and returns the ground model.
// object_index (optional): per object its index in `in`.
GroundModel RemoveGround(const Points& in, const GroundOptions& options, float range_m, Points* objects,
                         std::vector<int>* object_index = nullptr);

}  // namespace skygraph::perception
