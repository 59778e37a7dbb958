// The LiDAR's own geometry (issue 8): its beam elevations and its blind
// radius, per sensor model, so that the detector knows what the sensor
// cannot see. `--lidar_model` of rig.flags selects the model (HDL-32E when
// absent, docs/log_format.md).
//
//   model     beams  elevations (LiDAR frame, degrees)                        source
//   HDL-32E   32     -30.67 to +10.67 in steps of 4/3                            HDL-32E user's manual, firing table
//   VLP-32C   32     -25 to +15, dense (1/3 deg) around the horizon              VLP-32C user manual, laser table
//   VLP-16    16     -15 to +15 in steps of 2                                    VLP-16 user manual
//   HDL-64E   64     +2 to -8.33 (31 steps of 1/3), -8.83 to -24.33 (steps 1/2)  HDL-64E S2/S3 nominal (units are calibrated individually)
//
// The blind radius is 1 m for every model: the manuals give valid returns
// from a few centimetres, but within about 1 m the beams have not yet
// crossed the housing's view and returns are sparse or missing (the
// simulator's minimum range is 1 m too).
#pragma once

#include <string>
#include <vector>

namespace skygraph::perception {

struct SensorModel {
  std::string name;
  std::vector<double> beam_elevation_rad;  // ascending, LiDAR frame
  double blind_radius_m = 1.0;             // returns closer than this (3D range) do not exist, metres

  int beams() const { return static_cast<int>(beam_elevation_rad.size()); }
  double lowest_rad() const { return beam_elevation_rad.front(); }
  double highest_rad() const { return beam_elevation_rad.back(); }
  // Index of the beam nearest to an elevation.
  int NearestBeam(double elevation_rad) const;
  // Gap to the next beam above (beam < beams()-1) or below (beam > 0), radians; 0 outside.
  double GapAbove(int beam) const;
  double GapBelow(int beam) const;
};

// The model of a name (case and the characters '-', '_', ' ' ignored:
// "hdl32e" is HDL-32E); nullptr when unknown.
const SensorModel* FindSensorModel(const std::string& name);
// HDL-32E, the paper's sensor: the model when rig.flags names none.
const SensorModel& DefaultSensorModel();
// "HDL-32E, VLP-32C, VLP-16, HDL-64E" (for messages).
std::string SensorModelNames();

}  // namespace skygraph::perception
