// Velodyne HDL-32E model: 32 beams from -30.67 to +10.67 deg elevation, one
// turn per scan at the configured azimuth step, returns from the nearest
// surface within range with Gaussian range noise.
//
// A turn is swept, not frozen: column c (in firing order) is fired at
// t_mid + ColumnTime_s(c) at azimuth ColumnAzimuth_rad(c) in the LiDAR frame
// (x forward, y left, z up), with the rig and the moving vehicles where they
// are at that time, and its points are expressed in the LiDAR frame of that
// time: a raw, motion-distorted scan as a driver delivers it
// (docs/simulator.md, docs/log_format.md "LiDAR scans: per-point fields").
//
// The cast is 2.5-D and exact for this scene: every object is upright and
// the rig does not roll or pitch, so a column's vertical plane cuts each
// object's footprint once (a horizontal interval) and each of the 32 beams
// only tests the objects that the column's plane cuts. The rig's own car
// moves with the sensor: it is a fixed mask of ranges per ray. Casts are reused
// where nothing changes: a scene where nothing moves is cast once; with a
// static rig the static part is cast once and only the moving vehicles per
// scan.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "apps/sim/random.h"
#include "apps/sim/scene.h"
#include "perception/point_cloud.h"

namespace skygraph::sim {

inline constexpr int kHdl32Beams = 32;
inline constexpr double kHdl32LowestBeam_deg = -30.67;
inline constexpr double kHdl32HighestBeam_deg = 10.67;
// Elevation of beam b (0 = lowest), radians: equally spaced.
double Hdl32BeamElevation_rad(int beam);

struct LidarOptions {
  double azimuth_step_deg = 0.2;          // horizontal resolution, degrees
  double max_range_m = 70.0;              // metres
  double min_range_m = 1.0;               // a surface nearer gives no return and hides what is behind it, metres
  double noise_m = 0.02;                  // 1-sigma range noise, metres
  double rate_hz = 10.0;                  // turns per second
  bool clockwise = true;                  // seen from above (cw: the azimuth atan2(y, x) falls with time)
  double scan_start_azimuth_deg = 180.0;  // azimuth atan2(y, x) of the first column of a turn, degrees
  bool distortion = true;                 // false: every column at the middle of the turn (a compensated scan)
  std::string Validate() const;
  int Columns() const;                    // columns per turn
  // Azimuth atan2(y, x) of column c in the LiDAR frame, radians.
  double ColumnAzimuth_rad(int column) const;
  // Time of column c from the middle of the turn, seconds: (c / Columns() - 0.5) / rate_hz
  // (0 when distortion is off).
  double ColumnTime_s(int column) const;
};

// The noise-free returns of one turn, in firing order (column, then beam).
struct LidarReturns {
  std::vector<Eigen::Vector3f> dir_lidar;  // unit directions of the rays that hit, LiDAR frame at their own time
  std::vector<float> range_m;
  std::vector<float> time_s;               // from the middle of the turn
  std::vector<uint16_t> ring;              // beam, 0 = lowest
  std::vector<ObjectKind> kind;            // surface hit
  std::vector<int> id;                     // its Box::id / Cylinder::id (vehicles: the vehicle's id; ground -1)
  // Per vehicle id (Scene::NumVehicles()): rays of the turn that would hit
  // the vehicle within the maximum range if nothing but the rig's own car
  // were there (its silhouette), and the returns on it.
  std::vector<int> vehicle_silhouette;
  std::vector<int> vehicle_points;
};

// Casts the turns of a scene. Not thread-safe (keeps its caches).
class LidarScanner {
 public:
  LidarScanner(const Scene& scene, const LidarOptions& options);
  // The turn whose middle is at t_mid_s (seconds from the scenario start).
  const LidarReturns& Scan(double t_mid_s);
  const LidarOptions& options() const { return options_; }

  ~LidarScanner();
  LidarScanner(const LidarScanner&) = delete;
  LidarScanner& operator=(const LidarScanner&) = delete;

 private:
  struct Solid;  // an object's footprint and vertical extent, ready for column cuts
  struct Cut;    // a solid cut by one column's plane
  struct Hit;    // the nearest surface of one ray
  // Nearest surface of each beam of column `column` among solids (and the
  // ground when asked), the rig's car included; counts vehicle silhouettes.
  void CastColumn(const std::vector<Solid>& solids, int column, const Eigen::Vector2d& origin,
                  const Eigen::Vector2d& dir, double height_m, bool ground, Hit* hits, std::vector<int>* silhouette);
  void Emit(int column, const Hit* hits, double time_s);
  const Scene& scene_;
  const LidarOptions options_;
  std::vector<double> beam_tan_, beam_sec_;
  std::vector<Eigen::Vector3f> beam_dir_;  // per column and beam, unit, LiDAR frame
  std::vector<float> ego_range_m_;         // per column and beam: where the ray meets the rig's car (+inf: never)
  bool cached_all_ = false;                // nothing moves: out_ is the scan of every time
  std::vector<Hit> static_hits_;           // static rig: the nearest static surface per ray
  std::vector<int> static_silhouette_;     // ... and the parked vehicles' silhouettes
  bool static_cast_done_ = false;
  std::vector<Cut> cuts_;
  std::vector<Box> moving_;
  std::vector<Solid> solids_;
  LidarReturns out_;
};

// The LiDAR settings of a scenario (its lidar_* flags).
LidarOptions LidarOptionsOf(const ScenarioOptions& scenario);

// The scan as written: range noise, intensity by surface, ring, and the
// per-point time when with_time. *scan is overwritten (its buffers reused).
void NoisyScan(const LidarReturns& returns, double noise_m, bool with_time, Rng* rng, perception::Scan* scan);

}  // namespace skygraph::sim
