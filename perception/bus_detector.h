// The detection pipeline of one scan (paper section III, docs/perception.md):
//   crop (blind radius, ego box, range) -> [voxel grid] -> ground removal
//   -> Euclidean clustering (Algorithm 1) -> oriented box per cluster (eq. (1))
//   -> what the sensor cannot see of each bus-like cluster (visibility.h)
//   -> faces split by an occluder's shadow joined into one
//   -> classification on intervals (eq. (2)-(3), bus_classifier.h)
//   -> extension of each bus to its real size towards what is cut (Fig. 2).
// Everything is in the scan's own (LiDAR) frame; the sensor is at the origin.
#pragma once

#include <string>
#include <vector>

#include "perception/bus_classifier.h"
#include "perception/clustering.h"
#include "perception/oriented_box.h"
#include "perception/point_cloud.h"
#include "perception/segmentation.h"
#include "perception/sensor_model.h"
#include "perception/visibility.h"

namespace skygraph::perception {

// Pieces of one face split by the shadow of something in front (a
// pedestrian, a pole, a car): collinear, at the same offset, overlapping
// heights, and the edges facing each other cut by an occluder (or by the
// vehicle itself).
//
// The other way round, a face seen from the side with something standing
// next to it in one cluster (a pedestrian at a bus stop, a pole, a car
// parked in front of the bus): the face is the most populated band across
// the box, counted over the points at least face_upper_m above the ground
// (above cars and people, so a dense car side in front does not win; over
// all points when fewer than 30 are that high); points farther than
// face_band_m from it are not the face and are left out of the cluster
// (when the face holds at least face_min_fraction of the points counted).
// Any cluster wider than face_band_m is looked at, and towards the sensor
// the band ends at face_front_band_m: a pole 0.26-0.46 m in front of a bus's
// face (family seed 13194) made a box 0.58 m wide and the extended bus
// 0.5 m nearer than the bus.
struct FaceMergeOptions {
  double max_yaw_deg = 6.0;     // directions of the pieces differ by at most this, degrees
  double max_offset_m = 0.4;    // their faces nearer the sensor are at most this apart across, metres
  double max_gap_m = 6.0;       // the gap between them along the face is at most this, metres
  double face_band_m = 0.35;    // a side face seen with clutter: its points are within this of its band, metres (0: off)
  double face_front_band_m = 0.15;  // ... and no more than this in front of it (towards the sensor: the face is the bus's near side), metres
  double face_min_length_m = 4.0;   // ... for clusters at least this long, metres
  double face_min_fraction = 0.6;   // ... holding at least this fraction of the points
  double face_upper_m = 1.8;        // ... the band found among the points this high above the ground, metres (0: all points)
  // Vehicles in a row in one cluster (family seed 17091: a car parked 0.45 m
  // in front of a box truck; Table I's 0.5 m joins them, and together they
  // are a bus's length): a cluster at least row_min_length_m long (at most
  // twice a bus's max_length_m, a bus's max_width_m wide, reaching a bus's
  // min_height_m) is split
  // at a gap along its length of at least row_gap_m where the top measured
  // on one side (its highest point below the top beam) is at least
  // row_step_m below the top on the other side. A bus's side has no such
  // gap, and one split by a shadow keeps its height on both sides.
  double row_gap_m = 0.3;           // metres (0: off)
  double row_step_m = 0.8;          // metres
  double row_min_length_m = 6.0;    // metres
  std::string Validate() const;
};

struct DetectorOptions {
  std::string lidar_model;  // sensor model (sensor_model.h) for the blind radius and the beams; "": HDL-32E
  CropOptions crop;
  float voxel_m = 0.0f;  // voxel grid edge before ground removal, metres; 0 = off
  GroundOptions ground;
  float ground_margin_m = 2.0f;   // the ground under a box is the lowest point within this of its footprint, metres
  double box_ground_slope = 0.03; // ... and at most z0 + this * range (road grade, dimensionless)
  ClusterOptions cluster;
  ClusterMethod cluster_method = ClusterMethod::kGrid;  // grid (ours) or pcl (reference)
  BoxFitOptions box;
  VisibilityOptions visibility;
  FaceMergeOptions merge;
  BusClassOptions bus;
  BusSize bus_size;  // extension target (12.8 x 2.5 x 4.4 m)
  std::string Validate() const;
};

struct Detection {
  OrientedBox box;       // measured, LiDAR frame
  int points = 0;
  double ground_z_m = 0.0;  // ground under the box: lowest point around its footprint (GroundModel::LowestIn)
  ClusterView view;         // what is measured and what is cut (analysed for bus-like clusters only)
  bool bus = false;
  bool possible = false;    // not a bus, but one could look like this (bus_classifier.h); extended too
  BusEvidence evidence = BusEvidence::kNone;
  std::string why_not_bus;  // "" for a bus
  OrientedBox extended;     // the bus at its real size (only when bus or possible)
  std::vector<int> parts;   // a joined face: the detections (clusters) it is made of; empty for a cluster
  double time_s = 0.0;      // a (possible) bus of a raw scan: the mean time of its points, seconds from the scan time
};

struct DetectionResult {
  // Every cluster, in clustering order, then the faces joined from several
  // clusters (their parts say "part of face k" and are not buses).
  std::vector<Detection> detections;
  size_t input_points = 0;
  size_t cropped_points = 0;
  size_t object_points = 0;  // after ground removal (and the voxel grid)
  float ground_z0_m = 0.0f;
  int analysed = 0;          // clusters whose visibility was analysed (bus-like)
  int NumBuses() const;
  int NumPossible() const;
};

// Reusable: keeps its buffers between scans. Not thread-safe.
class BusDetector {
 public:
  // options must be valid (Validate() == "").
  explicit BusDetector(const DetectorOptions& options);
  // A scan that needs no deskewing: the points as measured.
  DetectionResult Detect(const Points& scan);
  // points: the scan at one instant (deskewed); raw: the same returns as the
  // sensor measured them (same order), for the visibility tests; ring: per
  // raw point, or empty (beams from the elevation); time_s: per raw point,
  // seconds from the scan time, or empty (a bus's time_s stays 0).
  DetectionResult Detect(const Points& points, const Points& raw, const std::vector<uint16_t>& ring,
                         const std::vector<float>& time_s = {});
  const DetectorOptions& options() const { return options_; }
  const SensorModel& sensor() const { return *sensor_; }
  // The non-ground points of the last Detect() (cluster indices refer to them).
  const Points& last_objects() const { return objects_; }
  const Clusters& last_clusters() const { return clusters_; }

 private:
  Detection Measure(const std::vector<int>& cluster, const GroundModel& ground) const;
  // Worth analysing: bus-sized enough (a whole bus, or a piece of one face).
  bool Screened(const Detection& d, const std::vector<int>& cluster, const Points& raw) const;
  bool CouldBeBusAlone(const Detection& d) const;
  // A return (raw, sensor at the origin) on the highest beam, from its
  // elevation: z |z| >= tan(e) |tan(e)| r^2 (no atan per point), e halfway
  // between the two highest beams.
  bool OnTopBeam(const Eigen::Vector3f& p) const;
  // Vehicles in a row (FaceMergeOptions::row_gap_m): true when split, *cluster
  // keeping one side and *rest getting the other.
  bool SplitRow(std::vector<int>* cluster, const Detection& d, const Points& raw, const std::vector<uint16_t>& ring,
                std::vector<int>* rest) const;
  // A side face with clutter in front of it: *cluster keeps the face only (true when trimmed).
  bool TrimToFace(std::vector<int>* cluster, const Detection& d) const;
  void Analyse(const std::vector<int>& cluster, const CropOptions& crop, Detection* d);
  void JoinFaces(const GroundModel& ground, const CropOptions& crop, std::vector<std::vector<int>>* members,
                 DetectionResult* r);
  // A shadowed end with the face going on past the shadow: the length's lower bound.
  void ContinuePastShadows(DetectionResult* r) const;
  void Classify(Detection* d, const std::vector<int>& cluster) const;

  DetectorOptions options_;
  const SensorModel* sensor_;
  CropOptions crop_;  // options_.crop with the blind radius resolved
  double top_beam_t2_ = 0.0;  // tan(e) |tan(e)| of OnTopBeam
  Points cropped_, voxels_, objects_;
  std::vector<int> cropped_index_, voxel_index_, object_index_;  // into the input scan
  Clusters clusters_;
  SensorScan sensor_scan_;
  RangeImage image_;  // of sensor_ at options_.visibility.column_deg
  std::vector<int> raw_scratch_;
};

}  // namespace skygraph::perception
