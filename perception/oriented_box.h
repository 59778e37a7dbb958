// Step 4 and 6: the oriented bounding box of a cluster (eq. (1): position,
// yaw, length, width, height) and the extension of a detected bus to its
// real size away from the sensor (Fig. 2).
//
// Yaw search: the L-shape "closeness" criterion (Zhang et al., 2017): for each
// candidate yaw in [0, 90) deg the points are projected on the two box axes,
// each point scores 1 / max(distance to its nearest box edge, d0), and the
// yaw with the highest score wins (coarse step, then steps halving down to
// the fine step around the best). On an L-shaped partial view both visible faces pull the edges onto
// them, where a minimum-area rectangle is biased by the missing corner.
#pragma once

#include <limits>

#include <string>
#include <vector>

#include <Eigen/Core>

#include "perception/point_cloud.h"

namespace skygraph::perception {

// An upright box in the frame of its points (the LiDAR frame).
struct OrientedBox {
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;   // of the length axis about +z, in (-pi/2, pi/2]
  double length_m = 0.0;  // along the yaw axis
  double width_m = 0.0;
  double height_m = 0.0;
  Eigen::Vector2d LengthAxis() const;  // unit, horizontal
  Eigen::Vector2d WidthAxis() const;   // LengthAxis rotated by +90 deg
  double BottomZ() const { return center_m.z() - 0.5 * height_m; }
  double TopZ() const { return center_m.z() + 0.5 * height_m; }
  // The 8 corners (bottom four, then top four).
  std::vector<Eigen::Vector3d> Corners() const;
};

struct BoxFitOptions {
  double coarse_step_deg = 5.0;   // yaw search step, degrees
  double fine_step_deg = 0.1;     // smallest step of the refinement around the best coarse yaw (steps halve from coarse/2), degrees
  double grid_m = 0.15;           // points are thinned to one per 2D cell of this size before the yaw search, metres
  double min_distance_m = 0.05;   // d0 of the closeness criterion, metres
  std::string Validate() const;
};

OrientedBox FitOrientedBox(const Points& points, const std::vector<int>& indices, const BoxFitOptions& options);

struct BusSize {
  double length_m = 12.8;  // Hong Kong double-decker (paper)
  double width_m = 2.5;
  double height_m = 4.4;
  std::string Validate() const;
};

// Which extents of a box the sensor did not see to their end (visibility.h
// gives them for a cluster; ExtendBox grows the box only along these).
struct CutExtents {
  bool end_min = false;  // the end at -length/2 along the length axis
  bool end_max = false;  // the end at +length/2
  bool top = false;      // the top (cut by the highest beam)
  double top_gap_m = 0.0;  // a seen top: height between its beam and the next beam up, metres
  double top_z_m = std::numeric_limits<double>::quiet_NaN();  // the object's seen top (ClusterView::TopZ; NaN: the box's), metres
  bool end_face = false;   // the box's length axis is across the bus (only its end face is seen)
};

// Extends a detected bus to its real size (Fig. 2), keeping what was seen:
//   - along the bus (the box's length axis, or its width axis when only the
//     end face is seen) towards the cut end(s) only: one end cut, the seen
//     end stays; both cut, about the centre; none cut, the length stays;
//   - across the bus away from the sensor (sensor_m: its position in the
//     box's frame), the face nearer the sensor stays;
//   - the bottom down to ground_z_m (or the box bottom if lower); a cut top
//     up to ground_z_m + size.height_m, a seen top stays (raised by half the
//     gap to the next beam, where the true top lies).
// Never shrinks.
OrientedBox ExtendBox(const OrientedBox& box, const BusSize& size, const Eigen::Vector3d& sensor_m, double ground_z_m,
                      const CutExtents& cut);

}  // namespace skygraph::perception
