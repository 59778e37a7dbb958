#include "apps/sim/scenario.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>

#include "apps/sim/scene.h"

namespace skygraph::sim {
namespace {

std::string Trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t' || s[a] == '\r')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\r')) --b;
  return s.substr(a, b - a);
}

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string item;
  std::stringstream ss(s);
  while (std::getline(ss, item, sep)) out.push_back(Trim(item));
  if (!s.empty() && s.back() == sep) out.push_back("");
  return out;
}

bool ToDouble(const std::string& s, double* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return end != nullptr && *end == '\0' && std::isfinite(*v);
}

// A whole number within the range of int ("2051", "1e3"); Validate() checks the meaning.
bool ToInt(const std::string& s, int* v) {
  double d = 0.0;
  if (!ToDouble(s, &d) || d != std::floor(d) || std::abs(d) > std::numeric_limits<int>::max()) return false;
  *v = static_cast<int>(d);
  return true;
}

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return buf;
}

// Parses "a,b,c" into exactly n numbers (or between n_min and n).
bool ToNumbers(const std::string& s, size_t n_min, size_t n_max, std::vector<double>* out) {
  out->clear();
  for (const std::string& item : Split(s, ',')) {
    double v = 0.0;
    if (!ToDouble(item, &v)) return false;
    out->push_back(v);
  }
  return out->size() >= n_min && out->size() <= n_max;
}

bool ParseStops(const std::vector<double>& v, size_t first, std::vector<Stop>* stops) {
  if ((v.size() - first) % 2 != 0) return false;
  for (size_t i = first; i + 1 < v.size(); i += 2) stops->push_back(Stop{v[i], v[i + 1]});
  return true;
}

bool ParseVehicleType(const std::string& s, VehicleType* t) {
  if (s == "bus") *t = VehicleType::kBus;
  else if (s == "car") *t = VehicleType::kCar;
  else if (s == "van") *t = VehicleType::kVan;
  else if (s == "truck") *t = VehicleType::kTruck;
  else return false;
  return true;
}

bool ParseBool(const std::string& s, bool* b) {
  if (s == "true" || s == "1") *b = true;
  else if (s == "false" || s == "0") *b = false;
  else return false;
  return true;
}

std::string IntervalText(const Interval& r) { return Num(r.min) + "," + Num(r.max); }

const char* const kBusBehaviours[] = {"parked", "overtaking", "overtaken", "oncoming", "stop_and_go"};

bool KnownBehaviour(const std::string& b) {
  for (const char* k : kBusBehaviours) {
    if (b == k) return true;
  }
  return false;
}

// The family's flags (--family_<name>=...): intervals, probabilities, lists.
// Returns false when the name is not a family flag; *error is set when the value is bad.
bool ApplyFamilyFlag(const std::string& name, const std::string& value, FamilyOptions* f, std::string* error) {
  const std::map<std::string, Interval*> intervals = {
      {"family_lidar_height_m", &f->lidar_height_m}, {"family_rig_speed_mps", &f->rig_speed_mps},
      {"family_buses", &f->buses}, {"family_bus_distance_m", &f->bus_distance_m},
      {"family_relative_speed_mps", &f->relative_speed_mps}, {"family_distractors", &f->distractors},
      {"family_cars", &f->cars}, {"family_pedestrians", &f->pedestrians}, {"family_poles", &f->poles},
      {"family_pavement_m", &f->pavement_m}, {"family_start_gps_tow_s", &f->start_gps_tow_s},
      {"family_cn0_fade_sigma_dbhz", &f->cn0_fade_sigma_dbhz}, {"family_cn0_fade_time_s", &f->cn0_fade_time_s}};
  const std::map<std::string, double*> probabilities = {
      {"family_rig_stop_probability", &f->rig_stop_probability},
      {"family_occluder_probability", &f->occluder_probability},
      {"family_open_side_probability", &f->open_side_probability},
      {"family_time_field_probability", &f->time_field_probability}};
  std::vector<double> v;
  if (const auto it = intervals.find(name); it != intervals.end()) {
    if (!ToNumbers(value, 2, 2, &v)) *error = "min,max";
    else *it->second = Interval{v[0], v[1]};
  } else if (const auto p = probabilities.find(name); p != probabilities.end()) {
    if (!ToDouble(value, p->second)) *error = "a probability";
  } else if (name == "family_building_heights_m") {
    f->building_heights_m.clear();
    for (const std::string& range : Split(value, ';')) {
      if (!ToNumbers(range, 2, 2, &v)) {
        *error = "height classes min,max;min,max;... in metres";
        return true;
      }
      f->building_heights_m.push_back(Interval{v[0], v[1]});
    }
  } else if (name == "family_rig_weights") {
    if (!ToNumbers(value, 3, 3, &v)) *error = "tripod,parked_car,moving_car weights";
    else f->rig_weights = Eigen::Vector3d(v[0], v[1], v[2]);
  } else if (name == "family_bus_behaviours") {
    f->bus_behaviours.clear();
    for (const std::string& b : Split(value, ',')) {
      if (!KnownBehaviour(b)) {
        *error = "a list of parked, overtaking, overtaken, oncoming, stop_and_go";
        return true;
      }
      f->bus_behaviours.push_back(b);
    }
  } else {
    return false;
  }
  return true;
}

std::string FamilyText(const FamilyOptions& f) {
  std::string s;
  const auto add = [&](const std::string& name, const std::string& value) { s += "--" + name + "=" + value + "\n"; };
  add("family", "random_street");
  add("family_lidar_height_m", IntervalText(f.lidar_height_m));
  add("family_rig_weights", Num(f.rig_weights.x()) + "," + Num(f.rig_weights.y()) + "," + Num(f.rig_weights.z()));
  add("family_rig_speed_mps", IntervalText(f.rig_speed_mps));
  add("family_rig_stop_probability", Num(f.rig_stop_probability));
  add("family_buses", IntervalText(f.buses));
  add("family_bus_distance_m", IntervalText(f.bus_distance_m));
  std::string behaviours;
  for (const std::string& b : f.bus_behaviours) behaviours += (behaviours.empty() ? "" : ",") + b;
  add("family_bus_behaviours", behaviours);
  add("family_relative_speed_mps", IntervalText(f.relative_speed_mps));
  add("family_occluder_probability", Num(f.occluder_probability));
  add("family_distractors", IntervalText(f.distractors));
  add("family_cars", IntervalText(f.cars));
  add("family_pedestrians", IntervalText(f.pedestrians));
  add("family_poles", IntervalText(f.poles));
  add("family_pavement_m", IntervalText(f.pavement_m));
  std::string heights;
  for (const Interval& r : f.building_heights_m) heights += (heights.empty() ? "" : ";") + IntervalText(r);
  add("family_building_heights_m", heights);
  add("family_open_side_probability", Num(f.open_side_probability));
  add("family_time_field_probability", Num(f.time_field_probability));
  add("family_start_gps_tow_s", IntervalText(f.start_gps_tow_s));
  add("family_cn0_fade_sigma_dbhz", IntervalText(f.cn0_fade_sigma_dbhz));
  add("family_cn0_fade_time_s", IntervalText(f.cn0_fade_time_s));
  return s;
}

// "" when the family's ranges are usable, else "--flag: what is wrong" with *flag its name.
std::string ValidateFamily(const FamilyOptions& f, std::string* flag) {
  const auto fail = [&](const std::string& name, const std::string& what) {
    *flag = name;
    return "--" + name + ": " + what;
  };
  const std::pair<const char*, const Interval*> intervals[] = {
      {"family_lidar_height_m", &f.lidar_height_m}, {"family_rig_speed_mps", &f.rig_speed_mps},
      {"family_buses", &f.buses}, {"family_bus_distance_m", &f.bus_distance_m},
      {"family_relative_speed_mps", &f.relative_speed_mps}, {"family_distractors", &f.distractors},
      {"family_cars", &f.cars}, {"family_pedestrians", &f.pedestrians}, {"family_poles", &f.poles},
      {"family_pavement_m", &f.pavement_m}, {"family_start_gps_tow_s", &f.start_gps_tow_s},
      {"family_cn0_fade_sigma_dbhz", &f.cn0_fade_sigma_dbhz}, {"family_cn0_fade_time_s", &f.cn0_fade_time_s}};
  for (const auto& [name, r] : intervals) {
    if (!(r->min <= r->max) || r->min < 0.0) return fail(name, "needs 0 <= min <= max");
  }
  const std::pair<const char*, const Interval*> counts[] = {{"family_buses", &f.buses},
                                                            {"family_distractors", &f.distractors},
                                                            {"family_cars", &f.cars},
                                                            {"family_pedestrians", &f.pedestrians},
                                                            {"family_poles", &f.poles}};
  for (const auto& [name, r] : counts) {
    if (r->min != std::floor(r->min) || r->max != std::floor(r->max) || r->max > 20.0) {
      return fail(name, "counts are whole numbers up to 20");
    }
  }
  if (f.lidar_height_m.min <= 0.0 || f.lidar_height_m.max > 5.0) return fail("family_lidar_height_m", "must be within (0, 5] m");
  if (f.rig_speed_mps.min <= 0.0 || f.rig_speed_mps.max > 20.0) return fail("family_rig_speed_mps", "must be within (0, 20] m/s");
  if (f.relative_speed_mps.min <= 0.0 || f.relative_speed_mps.max > 15.0) {
    return fail("family_relative_speed_mps", "must be within (0, 15] m/s");
  }
  if (f.bus_distance_m.min < 0.3) return fail("family_bus_distance_m", "a bus nearer than 0.3 m would touch the sensor");
  if (f.bus_distance_m.max > 30.0) return fail("family_bus_distance_m", "at most 30 m");
  if (f.pavement_m.min < 1.0) return fail("family_pavement_m", "at least 1 m (pedestrians and poles stand there)");
  if (f.building_heights_m.empty()) return fail("family_building_heights_m", "needs at least one height class");
  for (const Interval& r : f.building_heights_m) {
    if (!(r.min >= 3.0 && r.max >= r.min)) return fail("family_building_heights_m", "each class needs 3 m <= min <= max");
  }
  if (f.start_gps_tow_s.max >= kSecondsPerWeek) return fail("family_start_gps_tow_s", "must be below 604800 s");
  if (f.cn0_fade_sigma_dbhz.max > 20.0) return fail("family_cn0_fade_sigma_dbhz", "at most 20 dB-Hz");
  if (f.cn0_fade_time_s.min <= 0.0) return fail("family_cn0_fade_time_s", "must be > 0 s");
  const std::pair<const char*, double> probabilities[] = {
      {"family_rig_stop_probability", f.rig_stop_probability},
      {"family_occluder_probability", f.occluder_probability},
      {"family_open_side_probability", f.open_side_probability},
      {"family_time_field_probability", f.time_field_probability}};
  for (const auto& [name, p] : probabilities) {
    if (!(p >= 0.0 && p <= 1.0)) return fail(name, "must be a probability in [0, 1]");
  }
  if (!(f.rig_weights.minCoeff() >= 0.0) || !(f.rig_weights.sum() > 0.0)) {
    return fail("family_rig_weights", "weights must be >= 0 and not all 0");
  }
  if (f.bus_behaviours.empty() && f.buses.max > 0.0) return fail("family_bus_behaviours", "needs at least one behaviour");
  return "";
}

std::string StopsText(const std::vector<Stop>& stops) {
  std::string s;
  for (const Stop& st : stops) s += "," + Num(st.start_s) + "," + Num(st.duration_s);
  return s;
}

std::string RowText(const BuildingRowSpec& r) {
  if (!r.enabled) return "none";
  return Num(r.facade_m) + "," + Num(r.min_height_m) + "," + Num(r.max_height_m) + "," + Num(r.block_length_m) +
         "," + Num(r.gap_m) + "," + Num(r.depth_m);
}

}  // namespace

const char* VehicleTypeName(VehicleType type) {
  switch (type) {
    case VehicleType::kBus: return "bus";
    case VehicleType::kCar: return "car";
    case VehicleType::kVan: return "van";
    case VehicleType::kTruck: return "truck";
  }
  return "?";
}

Eigen::Vector3d VehicleSize(VehicleType type, const ScenarioOptions& options) {
  switch (type) {
    case VehicleType::kBus: return options.bus_size_m;
    case VehicleType::kCar: return {4.6, 1.8, 1.5};
    case VehicleType::kVan: return {5.3, 2.0, 2.3};
    case VehicleType::kTruck: return {7.5, 2.4, 3.6};
  }
  return {4.6, 1.8, 1.5};
}

Status ApplyScenarioFlag(const std::string& text, const std::string& where, int line, ScenarioOptions* o) {
  std::string s = Trim(text);
  if (s.rfind("--", 0) == 0) s = s.substr(2);
  const size_t eq = s.find('=');
  if (eq == std::string::npos) {
    return Status::Error(where + "expected --name=value, found '" + text + "'");
  }
  const std::string name = Trim(s.substr(0, eq));
  const std::string value = Trim(s.substr(eq + 1));
  const auto bad = [&](const std::string& expected) {
    return Status::Error(where + "--" + name + "=" + value + ": expected " + expected);
  };
  std::vector<double> v;
  // Scalars.
  const std::map<std::string, double*> doubles = {
      {"origin_lat_deg", &o->origin_lat_deg}, {"origin_lon_deg", &o->origin_lon_deg},
      {"ground_height_m", &o->ground_height_m}, {"start_gps_tow_s", &o->start_gps_tow_s},
      {"duration_s", &o->duration_s}, {"gnss_rate_hz", &o->gnss_rate_hz}, {"rig_along_m", &o->rig_along_m},
      {"rig_lateral_m", &o->rig_lateral_m}, {"rig_speed_mps", &o->rig_speed_mps},
      {"acceleration_mps2", &o->acceleration_mps2}, {"lidar_height_m", &o->lidar_height_m},
      {"lidar_rate_hz", &o->lidar_rate_hz}, {"lidar_azimuth_step_deg", &o->lidar_azimuth_step_deg},
      {"lidar_max_range_m", &o->lidar_max_range_m}, {"lidar_min_range_m", &o->lidar_min_range_m},
      {"lidar_noise_m", &o->lidar_noise_m}, {"lidar_mount_x_m", &o->lidar_mount_x_m},
      {"lidar_scan_start_azimuth_deg", &o->lidar_scan_start_azimuth_deg}, {"clock_bias_s", &o->clock_bias_s},
      {"clock_drift_sps", &o->clock_drift_sps}, {"clock_drift_noise_sps", &o->clock_drift_noise_sps},
      {"beidou_isb_m", &o->beidou_isb_m}, {"galileo_isb_m", &o->galileo_isb_m},
      {"cn0_zenith_dbhz", &o->cn0_zenith_dbhz}, {"cn0_horizon_dbhz", &o->cn0_horizon_dbhz},
      {"cn0_sat_sigma_dbhz", &o->cn0_sat_sigma_dbhz}, {"cn0_noise_dbhz", &o->cn0_noise_dbhz},
      {"cn0_fade_sigma_dbhz", &o->cn0_fade_sigma_dbhz}, {"cn0_fade_time_s", &o->cn0_fade_time_s},
      {"reflection_loss_db", &o->reflection_loss_db}, {"tracking_threshold_dbhz", &o->tracking_threshold_dbhz},
      {"min_elevation_deg", &o->min_elevation_deg}, {"code_sigma_45_m", &o->code_sigma_45_m},
      {"phase_sigma_m", &o->phase_sigma_m}, {"doppler_sigma_mps", &o->doppler_sigma_mps},
      {"multipath_max_elevation_deg", &o->multipath_max_elevation_deg},
      {"multipath_amplitude", &o->multipath_amplitude}, {"correlator_spacing_chips", &o->correlator_spacing_chips},
      {"sisre_m", &o->sisre_m}, {"iono_error_fraction", &o->iono_error_fraction},
      {"iono_truth_scale", &o->iono_truth_scale},
      {"tropo_temperature_c", &o->tropo_temperature_c}, {"tropo_pressure_hpa", &o->tropo_pressure_hpa},
      {"tropo_humidity", &o->tropo_humidity}};
  const auto it = doubles.find(name);
  if (it != doubles.end()) {
    if (!ToDouble(value, it->second)) return bad("a number");
    o->lines[name] = line;
    return Status::Ok();
  }
  if (name == "name") {
    if (value.empty()) return bad("a name");
    o->name = value;
  } else if (name == "seed") {
    char* end = nullptr;
    const unsigned long long seed = std::strtoull(value.c_str(), &end, 10);
    if (value.empty() || *end != '\0' || value[0] == '-') return bad("a non-negative integer");
    o->seed = seed;
  } else if (name == "start_gps_week") {
    if (!ToInt(value, &o->start_gps_week)) return bad("an integer GPS week");
  } else if (name == "lidar_keep_every") {
    if (!ToInt(value, &o->lidar_keep_every)) return bad("an integer");
  } else if (name == "second_frequency") {
    if (!ParseBool(value, &o->second_frequency)) return bad("true or false");
  } else if (name == "lidar" || name == "lidar_distortion" || name == "lidar_time_field") {
    bool* b = name == "lidar" ? &o->lidar : (name == "lidar_distortion" ? &o->lidar_distortion : &o->lidar_time_field);
    if (!ParseBool(value, b)) return bad("true or false");
  } else if (name == "lidar_rotation") {
    if (value != "cw" && value != "ccw") return bad("cw or ccw (seen from above)");
    o->lidar_clockwise = value == "cw";
  } else if (name == "rig_vehicle") {
    if (value != "car" && value != "none") return bad("car or none (a tripod)");
    o->rig_car = value == "car";
  } else if (name == "family") {
    if (value != "random_street" && value != "none") return bad("random_street or none");
    o->family.enabled = value == "random_street";
  } else if (name.rfind("family_", 0) == 0) {
    std::string error;
    if (!ApplyFamilyFlag(name, value, &o->family, &error)) {
      return Status::Error(where + "unknown flag --" + name + " (docs/simulator.md lists the scenario flags)");
    }
    if (!error.empty()) return bad(error);
  } else if (name == "systems") {
    o->systems = value;
  } else if (name == "nav") {
    o->nav = value;
  } else if (name == "route") {
    o->route.clear();
    for (const std::string& p : Split(value, ';')) {
      if (!ToNumbers(p, 2, 2, &v)) return bad("waypoints east,north;east,north;... in metres");
      o->route.emplace_back(v[0], v[1]);
    }
  } else if (name == "rig_stops") {
    o->rig_stops.clear();
    if (!value.empty() && (!ToNumbers(value, 2, 200, &v) || !ParseStops(v, 0, &o->rig_stops))) {
      return bad("start_s,duration_s pairs");
    }
  } else if (name == "antenna_in_lidar_m") {
    if (!ToNumbers(value, 3, 3, &v)) return bad("x,y,z in metres");
    o->antenna_in_lidar_m = Eigen::Vector3d(v[0], v[1], v[2]);
  } else if (name == "bus_size_m") {
    if (!ToNumbers(value, 3, 3, &v)) return bad("length,width,height in metres");
    o->bus_size_m = Eigen::Vector3d(v[0], v[1], v[2]);
  } else if (name == "buildings_left" || name == "buildings_right") {
    BuildingRowSpec& r = name == "buildings_left" ? o->buildings_left : o->buildings_right;
    if (value == "none") {
      r = BuildingRowSpec();
    } else {
      if (!ToNumbers(value, 5, 6, &v)) {
        return bad("facade_m,min_height_m,max_height_m,block_length_m,gap_m[,depth_m] or none");
      }
      r.enabled = true;
      r.facade_m = v[0];
      r.min_height_m = v[1];
      r.max_height_m = v[2];
      r.block_length_m = v[3];
      r.gap_m = v[4];
      if (v.size() == 6) r.depth_m = v[5];
      r.line = line;
    }
  } else if (name == "building") {
    const std::vector<std::string> f = Split(value, ',');
    std::vector<double> nums;
    if (f.size() != 6 || (f[2] != "left" && f[2] != "right") ||
        !ToNumbers(f[0] + "," + f[1] + "," + f[3] + "," + f[4] + "," + f[5], 5, 5, &nums)) {
      return bad("along_start_m,along_end_m,left|right,facade_m,depth_m,height_m");
    }
    o->buildings.push_back(BuildingSpec{nums[0], nums[1], f[2] == "left", nums[2], nums[3], nums[4], line});
  } else if (name == "vehicle") {
    const size_t comma = value.find(',');
    VehicleSpec spec;
    if (comma == std::string::npos || !ParseVehicleType(value.substr(0, comma), &spec.type)) {
      return bad("bus|car|van|truck,along_m,lateral_m[,speed_mps[,stop_start_s,stop_duration_s]...]");
    }
    if (!ToNumbers(value.substr(comma + 1), 2, 200, &v) || (v.size() > 3 && !ParseStops(v, 3, &spec.stops))) {
      return bad("bus|car|van|truck,along_m,lateral_m[,speed_mps[,stop_start_s,stop_duration_s]...]");
    }
    spec.along_m = v[0];
    spec.lateral_m = v[1];
    spec.speed_mps = v.size() > 2 ? v[2] : 0.0;
    spec.line = line;
    o->vehicles.push_back(spec);
  } else if (name == "pedestrian" || name == "pole") {
    if (!ToNumbers(value, 2, 2, &v)) return bad("along_m,lateral_m");
    (name == "pole" ? o->poles : o->pedestrians).push_back(PointSpec{v[0], v[1], line});
  } else {
    return Status::Error(where + "unknown flag --" + name + " (docs/simulator.md lists the scenario flags)");
  }
  o->lines[name] = line;
  return Status::Ok();
}

Result<ScenarioOptions> ReadScenarioFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Result<ScenarioOptions>::Error(path + ": cannot open the scenario file");
  ScenarioOptions o;
  o.source = path;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    // '#' starts a comment (at the line start or after a blank).
    for (size_t i = 0; i < line.size(); ++i) {
      if (line[i] == '#' && (i == 0 || line[i - 1] == ' ' || line[i - 1] == '\t')) {
        line.resize(i);
        break;
      }
    }
    if (Trim(line).empty()) continue;
    const std::string where = path + ":" + std::to_string(number) + ": ";
    const Status st = ApplyScenarioFlag(line, where, number, &o);
    if (!st.ok()) return st;
  }
  const std::string invalid = o.Validate();
  if (!invalid.empty()) return Result<ScenarioOptions>::Error(invalid);
  return o;
}

std::string ScenarioOptions::Where(const std::string& flag) const {
  const auto it = lines.find(flag);
  if (it != lines.end() && it->second <= 0) return "";  // set on a command line (--set), not in the file
  if (it == lines.end() || source.empty()) return source.empty() ? "" : source + ": ";
  return source + ":" + std::to_string(it->second) + ": ";
}

std::string ScenarioOptions::Validate() const {
  const auto at_line = [&](int line) {
    return source.empty() ? std::string() : source + ":" + std::to_string(line) + ": ";
  };
  struct Check {
    const char* flag;
    bool ok;
    const char* what;
    double value;
  };
  const Check checks[] = {
      {"origin_lat_deg", std::abs(origin_lat_deg) <= 85.0, "must be a latitude within +-85 deg", origin_lat_deg},
      {"origin_lon_deg", std::abs(origin_lon_deg) <= 180.0, "must be a longitude within +-180 deg", origin_lon_deg},
      {"ground_height_m", ground_height_m > -500.0 && ground_height_m < 9000.0,
       "must be an ellipsoidal height in (-500, 9000) m", ground_height_m},
      {"start_gps_tow_s", start_gps_tow_s >= 0.0 && start_gps_tow_s < kSecondsPerWeek,
       "must be in [0, 604800) s", start_gps_tow_s},
      {"start_gps_week", start_gps_week >= 1000 && start_gps_week <= 5000, "must be a GPS week in 1000..5000",
       static_cast<double>(start_gps_week)},
      {"duration_s", duration_s > 0.0 && duration_s <= 86400.0, "must be in (0, 86400] s", duration_s},
      {"gnss_rate_hz", gnss_rate_hz > 0.0 && gnss_rate_hz <= 20.0, "must be in (0, 20] Hz", gnss_rate_hz},
      {"rig_speed_mps", rig_speed_mps >= 0.0 && rig_speed_mps <= 40.0, "must be in [0, 40] m/s", rig_speed_mps},
      {"acceleration_mps2", acceleration_mps2 > 0.0 && acceleration_mps2 <= 10.0, "must be in (0, 10] m/s^2",
       acceleration_mps2},
      {"lidar_height_m", lidar_height_m > 0.0 && lidar_height_m <= 5.0,
       "must be a height above the ground in (0, 5] m (negative or zero heights are impossible)", lidar_height_m},
      {"antenna_in_lidar_m", lidar_height_m + antenna_in_lidar_m.z() > 0.0,
       "puts the antenna below the ground", antenna_in_lidar_m.z()},
      {"lidar_rate_hz", lidar_rate_hz > 0.0 && lidar_rate_hz <= 20.0, "must be in (0, 20] Hz", lidar_rate_hz},
      {"lidar_keep_every", lidar_keep_every >= 1, "must be >= 1", static_cast<double>(lidar_keep_every)},
      {"lidar_azimuth_step_deg", lidar_azimuth_step_deg >= 0.05 && lidar_azimuth_step_deg <= 5.0,
       "must be in [0.05, 5] deg", lidar_azimuth_step_deg},
      {"lidar_max_range_m", lidar_max_range_m > lidar_min_range_m && lidar_max_range_m <= 200.0,
       "must be above lidar_min_range_m and <= 200 m", lidar_max_range_m},
      {"lidar_min_range_m", lidar_min_range_m >= 0.0, "must be >= 0 m", lidar_min_range_m},
      {"lidar_noise_m", lidar_noise_m >= 0.0 && lidar_noise_m < 1.0, "must be in [0, 1) m", lidar_noise_m},
      {"lidar_scan_start_azimuth_deg", std::abs(lidar_scan_start_azimuth_deg) <= 360.0, "must be within +-360 deg",
       lidar_scan_start_azimuth_deg},
      {"lidar_mount_x_m", std::abs(lidar_mount_x_m) <= 5.0, "must be within +-5 m of the car's centre",
       lidar_mount_x_m},
      {"rig_speed_mps", rig_car || rig_speed_mps == 0.0, "needs a vehicle: a tripod (--rig_vehicle=none) is static",
       rig_speed_mps},
      {"lidar_height_m",
       !rig_car || std::abs(lidar_mount_x_m) >= 0.5 * VehicleSize(VehicleType::kCar, *this).x() ||
           lidar_height_m >= VehicleSize(VehicleType::kCar, *this).z() + 0.2,
       "puts a roof-mounted LiDAR less than 0.2 m above the car's 1.5 m roof (mount it at the front with "
       "--lidar_mount_x_m=2.45, or use --rig_vehicle=none)",
       lidar_height_m},
      {"clock_bias_s", std::abs(clock_bias_s) < 1e-3, "must be below 1 ms in magnitude", clock_bias_s},
      {"clock_drift_sps", std::abs(clock_drift_sps) < 1e-5, "must be below 1e-5 s/s", clock_drift_sps},
      {"clock_drift_noise_sps", clock_drift_noise_sps >= 0.0, "must be >= 0", clock_drift_noise_sps},
      {"cn0_zenith_dbhz", cn0_zenith_dbhz > cn0_horizon_dbhz && cn0_zenith_dbhz < 60.0,
       "must be above cn0_horizon_dbhz and below 60 dB-Hz", cn0_zenith_dbhz},
      {"cn0_horizon_dbhz", cn0_horizon_dbhz > 0.0, "must be > 0 dB-Hz", cn0_horizon_dbhz},
      {"cn0_sat_sigma_dbhz", cn0_sat_sigma_dbhz >= 0.0, "must be >= 0", cn0_sat_sigma_dbhz},
      {"cn0_noise_dbhz", cn0_noise_dbhz >= 0.0, "must be >= 0", cn0_noise_dbhz},
      {"cn0_fade_sigma_dbhz", cn0_fade_sigma_dbhz >= 0.0 && cn0_fade_sigma_dbhz <= 20.0, "must be in [0, 20] dB-Hz",
       cn0_fade_sigma_dbhz},
      {"cn0_fade_time_s", cn0_fade_time_s > 0.0, "must be > 0 s", cn0_fade_time_s},
      {"reflection_loss_db", reflection_loss_db >= 0.0, "must be >= 0 dB (a reflection loses power)",
       reflection_loss_db},
      {"tracking_threshold_dbhz", tracking_threshold_dbhz >= 0.0, "must be >= 0", tracking_threshold_dbhz},
      {"min_elevation_deg", min_elevation_deg >= 0.0 && min_elevation_deg < 90.0, "must be in [0, 90) deg",
       min_elevation_deg},
      {"code_sigma_45_m", code_sigma_45_m >= 0.0, "must be >= 0 m", code_sigma_45_m},
      {"phase_sigma_m", phase_sigma_m >= 0.0, "must be >= 0 m", phase_sigma_m},
      {"doppler_sigma_mps", doppler_sigma_mps >= 0.0, "must be >= 0 m/s", doppler_sigma_mps},
      {"multipath_max_elevation_deg", multipath_max_elevation_deg >= 0.0 && multipath_max_elevation_deg <= 90.0,
       "must be in [0, 90] deg", multipath_max_elevation_deg},
      {"multipath_amplitude", multipath_amplitude >= 0.0 && multipath_amplitude < 1.0,
       "must be in [0, 1) (a reflection is weaker than the direct signal)", multipath_amplitude},
      {"correlator_spacing_chips", correlator_spacing_chips > 0.0 && correlator_spacing_chips <= 1.0,
       "must be in (0, 1] chips", correlator_spacing_chips},
      {"sisre_m", sisre_m >= 0.0, "must be >= 0 m", sisre_m},
      {"iono_error_fraction", iono_error_fraction >= 0.0 && iono_error_fraction < 1.0, "must be in [0, 1)",
       iono_error_fraction},
      {"iono_truth_scale", iono_truth_scale >= 0.0 && iono_truth_scale <= 10.0, "must be in [0, 10]",
       iono_truth_scale},
      {"tropo_humidity", tropo_humidity >= 0.0 && tropo_humidity <= 1.0, "must be in [0, 1]", tropo_humidity},
      {"tropo_pressure_hpa", tropo_pressure_hpa > 800.0 && tropo_pressure_hpa < 1100.0,
       "must be in (800, 1100) hPa", tropo_pressure_hpa},
      {"tropo_temperature_c", tropo_temperature_c > -60.0 && tropo_temperature_c < 60.0,
       "must be in (-60, 60) C", tropo_temperature_c},
      {"bus_size_m", bus_size_m.minCoeff() > 0.0, "must be positive (length,width,height)", bus_size_m.minCoeff()},
  };
  for (const Check& c : checks) {
    if (!c.ok) return Where(c.flag) + "--" + c.flag + "=" + Num(c.value) + ": " + c.what;
  }
  for (const std::string& s : Split(systems, ',')) {
    if (s != "G" && s != "C" && s != "E") return Where("systems") + "--systems=" + systems + ": expected G, C and/or E";
  }
  if (route.size() < 2) return Where("route") + "--route: expected at least two waypoints";
  // The scene is a street in the local frame of the origin, and its building
  // rows are laid along the whole route: a route beyond that frame (or of
  // 1e29 m, found by fuzz_scenario: rows of 1e28 buildings) is refused.
  double length_m = 0.0;
  for (size_t i = 0; i < route.size(); ++i) {
    if (!route[i].allFinite() || route[i].cwiseAbs().maxCoeff() > kMaxRouteExtent_m) {
      return Where("route") + "--route: waypoint " + std::to_string(i + 1) + " (" + Num(route[i].x()) + "," +
             Num(route[i].y()) + ") is more than " + Num(kMaxRouteExtent_m) + " m from the origin";
    }
    if (i == 0) continue;
    const double segment_m = (route[i] - route[i - 1]).norm();
    if (segment_m < 1.0) return Where("route") + "--route: waypoints closer than 1 m";
    length_m += segment_m;
  }
  if (length_m > kMaxRouteLength_m) {
    return Where("route") + "--route: " + Num(length_m) + " m long, more than " + Num(kMaxRouteLength_m) + " m";
  }
  for (const Stop& s : rig_stops) {
    if (s.duration_s <= 0.0 || s.start_s < 0.0) return Where("rig_stops") + "--rig_stops: stops need start >= 0 and duration > 0";
  }
  for (const BuildingRowSpec* r : {&buildings_left, &buildings_right}) {
    if (!r->enabled) continue;
    const char* flag = r == &buildings_left ? "buildings_left" : "buildings_right";
    if (!(r->facade_m > 0.0)) return at_line(r->line) + "--" + flag + ": facade_m must be > 0 m";
    if (!(r->min_height_m > 0.0) || !(r->max_height_m >= r->min_height_m)) {
      return at_line(r->line) + "--" + flag + ": heights must be > 0 m with min <= max (min " + Num(r->min_height_m) +
             ", max " + Num(r->max_height_m) + ")";
    }
    if (!(r->block_length_m >= 5.0) || !(r->gap_m >= 0.0) || !(r->depth_m > 0.0)) {
      return at_line(r->line) + "--" + flag + ": block_length_m must be >= 5 m, gap_m >= 0, depth_m > 0";
    }
  }
  for (const BuildingSpec& b : buildings) {
    if (!(b.height_m > 0.0) || !(b.depth_m > 0.0) || !(b.facade_m > 0.0) || !(b.along_end_m > b.along_start_m)) {
      return at_line(b.line) + "--building: needs along_end > along_start and positive facade, depth, height (height " +
             Num(b.height_m) + " m)";
    }
  }
  for (const VehicleSpec& v : vehicles) {
    if (std::abs(v.speed_mps) > 40.0) return at_line(v.line) + "--vehicle: speed must be in [-40, 40] m/s (negative: oncoming)";
    for (const Stop& s : v.stops) {
      if (s.duration_s <= 0.0 || s.start_s < 0.0) return at_line(v.line) + "--vehicle: stops need start >= 0 and duration > 0";
    }
  }
  if (family.enabled) {
    // The scene is drawn from the family (apps/sim/family.h) and checked then.
    std::string flag;
    const std::string f = ValidateFamily(family, &flag);
    return f.empty() ? "" : Where(flag) + f;
  }
  // Geometry: nothing inside a building, nothing on the rig, the rig on the route.
  const Scene scene(*this);
  return scene.CheckPlacement();
}

std::string ScenarioOptions::ToFlags() const {
  std::string s;
  const auto add = [&](const std::string& name, const std::string& value) { s += "--" + name + "=" + value + "\n"; };
  add("name", name);
  add("seed", std::to_string(seed));
  add("origin_lat_deg", Num(origin_lat_deg));
  add("origin_lon_deg", Num(origin_lon_deg));
  add("ground_height_m", Num(ground_height_m));
  add("start_gps_week", std::to_string(start_gps_week));
  add("start_gps_tow_s", Num(start_gps_tow_s));
  add("duration_s", Num(duration_s));
  add("gnss_rate_hz", Num(gnss_rate_hz));
  add("systems", systems);
  add("nav", nav);
  std::string r;
  for (const Eigen::Vector2d& p : route) r += (r.empty() ? "" : ";") + Num(p.x()) + "," + Num(p.y());
  add("route", r);
  add("rig_along_m", Num(rig_along_m));
  add("rig_lateral_m", Num(rig_lateral_m));
  add("rig_speed_mps", Num(rig_speed_mps));
  std::string stops = StopsText(rig_stops);
  add("rig_stops", stops.empty() ? "" : stops.substr(1));
  add("acceleration_mps2", Num(acceleration_mps2));
  add("lidar_height_m", Num(lidar_height_m));
  add("antenna_in_lidar_m", Num(antenna_in_lidar_m.x()) + "," + Num(antenna_in_lidar_m.y()) + "," +
                                Num(antenna_in_lidar_m.z()));
  add("rig_vehicle", rig_car ? "car" : "none");
  add("lidar_mount_x_m", Num(lidar_mount_x_m));
  add("lidar", lidar ? "true" : "false");
  add("second_frequency", second_frequency ? "true" : "false");
  add("lidar_rate_hz", Num(lidar_rate_hz));
  add("lidar_keep_every", std::to_string(lidar_keep_every));
  add("lidar_azimuth_step_deg", Num(lidar_azimuth_step_deg));
  add("lidar_max_range_m", Num(lidar_max_range_m));
  add("lidar_min_range_m", Num(lidar_min_range_m));
  add("lidar_noise_m", Num(lidar_noise_m));
  add("lidar_distortion", lidar_distortion ? "true" : "false");
  add("lidar_rotation", lidar_clockwise ? "cw" : "ccw");
  add("lidar_scan_start_azimuth_deg", Num(lidar_scan_start_azimuth_deg));
  add("lidar_time_field", lidar_time_field ? "true" : "false");
  add("buildings_left", RowText(buildings_left));
  add("buildings_right", RowText(buildings_right));
  for (const BuildingSpec& b : buildings) {
    add("building", Num(b.along_start_m) + "," + Num(b.along_end_m) + "," + (b.left ? "left" : "right") + "," +
                        Num(b.facade_m) + "," + Num(b.depth_m) + "," + Num(b.height_m));
  }
  for (const VehicleSpec& v : vehicles) {
    add("vehicle", std::string(VehicleTypeName(v.type)) + "," + Num(v.along_m) + "," + Num(v.lateral_m) + "," +
                       Num(v.speed_mps) + StopsText(v.stops));
  }
  for (const PointSpec& p : pedestrians) add("pedestrian", Num(p.along_m) + "," + Num(p.lateral_m));
  for (const PointSpec& p : poles) add("pole", Num(p.along_m) + "," + Num(p.lateral_m));
  add("bus_size_m", Num(bus_size_m.x()) + "," + Num(bus_size_m.y()) + "," + Num(bus_size_m.z()));
  const std::pair<const char*, double> scalars[] = {
      {"clock_bias_s", clock_bias_s}, {"clock_drift_sps", clock_drift_sps},
      {"clock_drift_noise_sps", clock_drift_noise_sps}, {"beidou_isb_m", beidou_isb_m},
      {"galileo_isb_m", galileo_isb_m}, {"cn0_zenith_dbhz", cn0_zenith_dbhz},
      {"cn0_horizon_dbhz", cn0_horizon_dbhz}, {"cn0_sat_sigma_dbhz", cn0_sat_sigma_dbhz},
      {"cn0_noise_dbhz", cn0_noise_dbhz}, {"cn0_fade_sigma_dbhz", cn0_fade_sigma_dbhz},
      {"cn0_fade_time_s", cn0_fade_time_s}, {"reflection_loss_db", reflection_loss_db},
      {"tracking_threshold_dbhz", tracking_threshold_dbhz}, {"min_elevation_deg", min_elevation_deg},
      {"code_sigma_45_m", code_sigma_45_m}, {"phase_sigma_m", phase_sigma_m},
      {"doppler_sigma_mps", doppler_sigma_mps}, {"multipath_max_elevation_deg", multipath_max_elevation_deg},
      {"multipath_amplitude", multipath_amplitude}, {"correlator_spacing_chips", correlator_spacing_chips},
      {"sisre_m", sisre_m}, {"iono_error_fraction", iono_error_fraction},
      {"iono_truth_scale", iono_truth_scale}, {"tropo_temperature_c", tropo_temperature_c}, {"tropo_pressure_hpa", tropo_pressure_hpa},
      {"tropo_humidity", tropo_humidity}};
  for (const auto& [n, v] : scalars) add(n, Num(v));
  if (family.enabled) s += FamilyText(family);
  return s;
}

}  // namespace skygraph::sim
