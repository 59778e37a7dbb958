// What the sensor can and cannot see of a cluster (issue 8; the paper's
// Fig. 2: the LiDAR scans the part ABCD of the bus, which is extended to
// ABFE). For every cluster that could be (part of) a bus, each extent is
// either measured or cut, and by what:
//   top     by the highest beam (the cluster has returns of the top beam);
//   bottom  by the lowest beam, by the ground removal (the bottom is within
//           ground_cut_m of the ground), or by something in front of it (the
//           returns just below the cluster's lowest ones are nearer: a car in
//           front, the vehicle's own roof);
//   ends    (along the length axis) by an occluder in front (a nearer return
//           just outside the cluster's silhouette edge, in the same beam), by
//           the crop (the face continues into the blind radius or the ego
//           box, or the occluding returns are the vehicle's own), by the
//           maximum range, or by the view itself ("unseen": the face goes on
//           past the edge, sampled too sparsely to stay one cluster at a
//           grazing angle, or the far end of a box seen end-on);
//   width   measured when an end face is seen (an L-shaped cluster), else
//           unseen (a single face: its depth is not observed).
//
// The test works on a range image of the scan as the sensor measured it
// (raw directions, before deskewing): columns of column_deg in azimuth,
// rows = the sensor model's beams (the PCD's `ring` when given, else the
// beam nearest to the point's elevation), each cell holding the nearest
// non-ground return. Only the columns around the clusters asked about are
// filled, so a scan without bus-like clusters costs nothing.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "perception/oriented_box.h"
#include "perception/point_cloud.h"
#include "perception/segmentation.h"
#include "perception/sensor_model.h"

namespace skygraph::perception {

enum class Cut : uint8_t { kNone, kTopBeam, kLowestBeam, kGround, kOccluder, kCrop, kRange, kUnseen };
const char* CutName(Cut cut);

struct VisibilityOptions {
  double column_deg = 0.5;             // azimuth bin of the range image, degrees
  double look_deg = 1.0;               // an occluder is looked for at least this far past an edge, degrees
  double look_m = 0.6;                 // ... or this far at the edge's range, whichever is wider, metres
  double occluder_margin_m = 0.5;      // a return this much nearer than the edge (horizontal range) is in front of it, metres
  double continuation_m = 0.35;        // a return this close to the face's line past an edge continues the face, metres
  double edge_tolerance_m = 0.3;       // beams whose extreme is within this of the silhouette edge define the edge, metres
  double min_cut_fraction = 0.5;       // an edge (or the bottom) is cut when at least this fraction of its beams is
  double face_min_width_m = 1.0;       // a cluster at least this wide shows an end face: its width is measured, metres
  double ground_cut_m = 0.45;          // a bottom this close above the ground is cut by the ground removal, metres
  double under_margin_m = 0.3;         // "open under": the road is seen this far behind the face ("closed": this close to it), metres ...
  int under_beams = 3;                 // ... in one of this many beams below the lowest return of a column ...
  int under_min_columns = 3;           // ... in at least this many columns (and fewer checked: unknown) ...
  double under_min_fraction = 0.05;    // ... and this fraction of them; else "closed under"
  // An end that looks seen is cut by an occluder within the sensor's blind
  // radius (no return) when, in the two columns past it, at least this many
  // of the beams below the cluster return nothing where, just inside the
  // edge, they meet the road or something (and at least min_cut_fraction of
  // those beams; 0: off). A beam that steep always returns from a few metres
  // unless something nearer than the minimum range stops it.
  int blind_min_beams = 3;
  // The face goes on above the cluster's top when the beams over it return
  // on the same face (within continuation_m): a wall farther than the beams'
  // spacing allows the clustering to join splits into bands of one or two
  // beams, each of a bus's height. Its top is then that of the face
  // (ClusterView::continued_top_z_m). false: the cluster's own top.
  bool top_continuation = true;
  double min_piece_length_m = 1.5;     // shorter clusters are not analysed (no bus, no piece of a bus face), metres
  double max_hidden_bottom_m = 3.0;    // clusters whose bottom is higher above the ground are not analysed, metres
                                       // (a bus's bottom hidden by a van or a car in front is lower)
  std::string Validate() const;
};

// Every extent of one cluster, measured (kNone) or cut.
struct ClusterView {
  bool analysed = false;     // false: nothing is known (the cluster was not a candidate); every extent counts as measured
  Cut top = Cut::kNone;
  Cut bottom = Cut::kNone;
  Cut end_min = Cut::kNone;  // the end at -length/2 along the box's length axis
  Cut end_max = Cut::kNone;  // the end at +length/2
  Cut width = Cut::kNone;    // kUnseen: one face only; kOccluder/kCrop/...: the end face's outer edge is cut
  // Below the cluster: the rays under its lowest returns reach the road
  // behind its face (kOpen: a vehicle on wheels, the road seen under it),
  // or the face goes on down into the road (kClosed: a wall), or neither
  // is seen (kUnknown: the bottom is cut by the lowest beam or hidden).
  enum class Under : uint8_t { kUnknown, kOpen, kClosed };
  Under under = Under::kUnknown;
  double top_gap_m = 0.0;    // a measured top: the height between the top's beam and the next beam up at its range, metres
  // The face goes on above the cluster (VisibilityOptions::top_continuation):
  // the highest return of its continuation, z in the box's frame, metres;
  // NaN when it does not. top and top_gap_m are then those of that return.
  double continued_top_z_m = std::numeric_limits<double>::quiet_NaN();
  // The object's top: the cluster's, or its face's where that goes on above it.
  double TopZ(const OrientedBox& box) const {
    return std::isnan(continued_top_z_m) ? box.TopZ() : std::max(box.TopZ(), continued_top_z_m);
  }
  double range_m = 0.0;      // horizontal range of the cluster's nearest return, metres
  // A face whose end is in a shadow and that goes on past it (a cluster in
  // line beyond the occluder): the object is at least this long, metres (0: none).
  double continued_length_m = 0.0;
  int CutEnds() const { return (end_min != Cut::kNone) + (end_max != Cut::kNone); }
  // "top: top beam; ends: occluder / none; width: unseen" (for reasons and logs).
  std::string Describe() const;
};

// The scan as the sensor measured it, for the visibility tests.
struct SensorScan {
  const Points* raw = nullptr;                 // every return in the sensor's frame at its own time (as read)
  const std::vector<uint16_t>* ring = nullptr; // per raw point, or null / empty: rows from the elevation
  const Points* cropped_frame = nullptr;       // the same returns in the frame the crop was applied in (deskewed)
  const CropOptions* crop = nullptr;           // the crop: returns in its blind radius or ego box are the vehicle's own
  std::vector<uint8_t> kind;                   // per raw point: kOther (cropped), kObject (non-ground), kEgo, kGround
  static constexpr uint8_t kOther = 0, kObject = 1, kEgo = 2, kGround = 3;
};

class RangeImage {
 public:
  // Fills the cells of the wanted columns (column_deg bins of atan2(y, x)
  // from 0) with the nearest object or ego return of scan whose horizontal
  // range is at most the column's limit (farther returns can neither hide
  // nor continue what is asked about; a limit of 0: the column is not wanted),
  // and with the farthest and nearest ground returns up to kGroundReach_m
  // beyond it (the road seen under a vehicle lies behind its face). Ties go
  // to the lowest index.
  RangeImage(const SensorModel& model, double column_deg);
  static constexpr float kGroundReach_m = 5.0f;
  // Marks the vehicle's own returns it meets in scan->kind (kEgo).
  void Build(SensorScan* scan, const std::vector<float>& range_limit_m);
  int columns() const { return columns_; }
  int rows() const { return rows_; }
  // Azimuth column of a point: its pseudo-angle (one division, monotonic in
  // the azimuth) through a table of 4096 bins per quadrant (0.02 deg).
  int Column(const Eigen::Vector3f& p) const { return column_of_angle_[AngleBin(p.x(), p.y(), column_of_angle_.size())]; }
  // The pseudo-angle bin of (x, y) in a table of `bins` bins (0 at the origin).
  static size_t AngleBin(float x, float y, size_t bins) {
    const float ax = std::abs(x), ay = std::abs(y);
    if (ax + ay == 0.0f) return 0;
    float a;
    if (y >= 0.0f) a = x >= 0.0f ? y / (x + y) : 1.0f + ax / (ax + y);
    else a = x < 0.0f ? 2.0f + ay / (ax + ay) : 3.0f + x / (x + ay);
    return std::min(static_cast<size_t>(a * kAngleBins), bins - 1);
  }
  // Raises *range_limit_m (sized columns()) over the columns of a box's
  // footprint and extra_columns on both sides to its farthest corner plus margin_m.
  void Want(const OrientedBox& box, int extra_columns, float margin_m, std::vector<float>* range_limit_m) const;
  int Row(const Eigen::Vector3f& p, int raw_index) const;
  // The cell of an object return that Build binned (column -1: not binned;
  // valid for the returns Build saw as objects or the vehicle's own).
  struct PointCell {
    int16_t column = -1, row = -1;
  };
  PointCell CellOf(int raw_index) const { return point_cell_[static_cast<size_t>(raw_index)]; }
  // The farthest / nearest ground return of a cell (indices into scan.raw), -1 when none.
  int FarGround(int column, int row) const { return ground_[Index(column, row)].far; }
  int NearGround(int column, int row) const { return ground_[Index(column, row)].near; }
  // Index (into scan.raw) of the nearest return of a cell, -1 when empty.
  int Nearest(int column, int row) const { return object_[Index(column, row)].nearest; }
  int Wrap(int column) const {
    if (static_cast<unsigned>(column) < static_cast<unsigned>(columns_)) return column;
    return ((column % columns_) + columns_) % columns_;
  }
  // Unit direction of the middle of a cell (its column's azimuth, its beam's elevation).
  Eigen::Vector3d CellDirection(int column, int row) const;

 private:
  // The beam of an elevation z / r (r: horizontal range), from the table.
  int RowOfElevation(float z, float r) const;
  size_t Index(int column, int row) const { return static_cast<size_t>(Wrap(column)) * rows_ + row; }
  const SensorScan* scan_ = nullptr;
  const SensorModel* model_ = nullptr;
  static constexpr float kAngleBins = 4096.0f;  // per quadrant of the pseudo-angle
  std::vector<int16_t> column_of_angle_;
  std::vector<uint8_t> row_of_tan_;    // beam per bin of tan(elevation) over [-kTanLimit, kTanLimit]
  float tan_scale_ = 0.0f;            // bins per unit of tan(elevation)
  double column_rad_ = 0.0;
  int columns_ = 0, rows_ = 0;
  // Per cell (column-major), what Build keeps: each kind in one record, so
  // that a return updates one cache line.
  struct ObjectCell {
    float r2 = std::numeric_limits<float>::infinity();  // squared horizontal range of the nearest
    int nearest = -1;
  };
  struct GroundCell {
    float far_r2 = -1.0f, near_r2 = std::numeric_limits<float>::infinity();  // squared horizontal ranges
    int far = -1, near = -1;
  };
  std::vector<ObjectCell> object_;
  std::vector<PointCell> point_cell_;  // per raw point
  std::vector<GroundCell> ground_;
  std::vector<float> limit2_, ground_limit2_;  // per column, squared: objects' and ground's range limits
};

// The view of one cluster. raw_indices: its points in scan.raw; box: its
// oriented box (deskewed frame, sensor at the origin); ground_z_m: the ground
// under it; crop: what was cropped (ego box, blind radius, range).
ClusterView AnalyseCluster(const SensorScan& scan, const RangeImage& image, const SensorModel& model,
                           const std::vector<int>& raw_indices, const OrientedBox& box, double ground_z_m,
                           const CropOptions& crop, const VisibilityOptions& options);

}  // namespace skygraph::perception
