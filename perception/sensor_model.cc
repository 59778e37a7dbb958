#include "perception/sensor_model.h"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace skygraph::perception {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

SensorModel Make(const std::string& name, std::vector<double> elevations_deg) {
  SensorModel m;
  m.name = name;
  std::sort(elevations_deg.begin(), elevations_deg.end());
  for (double e : elevations_deg) m.beam_elevation_rad.push_back(e * kDeg);
  return m;
}

std::vector<SensorModel> BuildModels() {
  std::vector<SensorModel> models;
  std::vector<double> e;
  for (int k = 0; k < 32; ++k) e.push_back(-30.67 + k * (41.34 / 31.0));
  models.push_back(Make("HDL-32E", e));
  models.push_back(Make("VLP-32C", {-25.0, -15.639, -11.31, -8.843, -7.254, -6.148, -5.333, -4.667, -4.0, -3.667, -3.333,
                                    -3.0, -2.667, -2.333, -2.0, -1.667, -1.333, -1.0, -0.667, -0.333, 0.0, 0.333, 0.667,
                                    1.0, 1.333, 1.667, 2.333, 3.333, 4.667, 7.0, 10.333, 15.0}));
  e.clear();
  for (int k = 0; k < 16; ++k) e.push_back(-15.0 + 2.0 * k);
  models.push_back(Make("VLP-16", e));
  e.clear();
  for (int k = 0; k < 32; ++k) e.push_back(2.0 - k * (10.33 / 31.0));
  for (int k = 0; k < 32; ++k) e.push_back(-8.83 - 0.5 * k);
  models.push_back(Make("HDL-64E", e));
  return models;
}

const std::vector<SensorModel>& Models() {
  static const std::vector<SensorModel> models = BuildModels();
  return models;
}

std::string Key(const std::string& name) {
  std::string k;
  for (char c : name) {
    if (c == '-' || c == '_' || c == ' ') continue;
    k.push_back(static_cast<char>(std::toupper(static_cast<unsigned char>(c))));
  }
  return k;
}

}  // namespace

int SensorModel::NearestBeam(double elevation_rad) const {
  const auto it = std::lower_bound(beam_elevation_rad.begin(), beam_elevation_rad.end(), elevation_rad);
  if (it == beam_elevation_rad.begin()) return 0;
  if (it == beam_elevation_rad.end()) return beams() - 1;
  const int hi = static_cast<int>(it - beam_elevation_rad.begin());
  return elevation_rad - beam_elevation_rad[hi - 1] < beam_elevation_rad[hi] - elevation_rad ? hi - 1 : hi;
}

double SensorModel::GapAbove(int beam) const {
  return beam >= 0 && beam + 1 < beams() ? beam_elevation_rad[beam + 1] - beam_elevation_rad[beam] : 0.0;
}

double SensorModel::GapBelow(int beam) const {
  return beam > 0 && beam < beams() ? beam_elevation_rad[beam] - beam_elevation_rad[beam - 1] : 0.0;
}

const SensorModel* FindSensorModel(const std::string& name) {
  const std::string k = Key(name);
  for (const SensorModel& m : Models()) {
    if (Key(m.name) == k) return &m;
  }
  return nullptr;
}

const SensorModel& DefaultSensorModel() { return Models().front(); }

std::string SensorModelNames() {
  std::string s;
  for (const SensorModel& m : Models()) s += (s.empty() ? "" : ", ") + m.name;
  return s;
}

}  // namespace skygraph::perception
