// Scenario of the simulator: a flag file (config/scenarios/*.flags, one
// "--name=value" a line, '#' comments) parsed into ScenarioOptions. Unlike a
// gflags flag file, object flags (--vehicle, --pedestrian, --pole,
// --building) may repeat, and every error names the file and the line.
// docs/simulator.md describes every flag.
//
// Geometry is given along a route: a polyline of waypoints in the local ENU
// frame of the scenario origin (metres, ground at up = 0). A place on the
// street is (along_m, lateral_m): distance along the route from its first
// waypoint, and offset to the left of the direction of travel.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/gps_time.h"
#include "core/status.h"

namespace skygraph::sim {

// Vehicle classes with their default size (length x width x height, metres).
enum class VehicleType { kBus, kCar, kVan, kTruck };
const char* VehicleTypeName(VehicleType type);

// A stop of a moving thing: target speed 0 during [start_s, start_s + duration_s)
// (seconds from the scenario start).
struct Stop {
  double start_s = 0.0;
  double duration_s = 0.0;
};

struct VehicleSpec {
  VehicleType type = VehicleType::kCar;
  double along_m = 0.0;    // initial position of the vehicle's centre along the route
  double lateral_m = 0.0;  // left of the route, metres
  double speed_mps = 0.0;  // cruise speed along the route, m/s; 0: parked, < 0: oncoming traffic
  std::vector<Stop> stops;
  int line = 0;            // line of the scenario file (0: not from a file)
};

struct PointSpec {  // a pedestrian or a pole
  double along_m = 0.0;
  double lateral_m = 0.0;
  int line = 0;
};

// A row of building blocks on one side of the street, along every route
// segment (interrupted at corners by the crossing street).
struct BuildingRowSpec {
  bool enabled = false;
  double facade_m = 15.0;        // distance of the facades from the route, metres
  double min_height_m = 20.0;    // block heights are uniform in [min, max], metres
  double max_height_m = 60.0;
  double block_length_m = 30.0;  // mean block length along the street, metres (+-30 %)
  double gap_m = 0.0;            // gap between blocks, metres
  double depth_m = 20.0;         // depth of the blocks away from the street, metres
  int line = 0;
};

// One explicit building block on one side of the street.
struct BuildingSpec {
  double along_start_m = 0.0;
  double along_end_m = 0.0;
  bool left = true;
  double facade_m = 15.0;
  double depth_m = 20.0;
  double height_m = 30.0;
  int line = 0;
};

// A closed interval [min, max] of a drawn quantity.
struct Interval {
  double min = 0.0;
  double max = 0.0;
};

// The ranges of a randomized scene family (--family=random_street): the
// seed draws one explicit scene from them (apps/sim/family.h); the drawn
// scene replaces the route, rig, LiDAR mount, buildings and traffic of the
// file and keeps its other settings. docs/simulator.md describes the draw.
struct FamilyOptions {
  bool enabled = false;                         // --family=random_street (none: off)
  Interval lidar_height_m{0.8, 2.2};            // LiDAR optical centre above the ground, metres
  Eigen::Vector3d rig_weights{1.0, 1.0, 2.0};   // relative odds of a tripod, a parked car, a moving car
  Interval rig_speed_mps{3.0, 10.0};            // cruise speed of a moving rig, m/s
  double rig_stop_probability = 0.3;            // a moving rig stops once (2-8 s)
  Interval buses{0, 3};                         // number of double-deckers (whole numbers)
  Interval bus_distance_m{1.2, 10.0};           // lateral distance of a bus's near face from the sensor, metres
  std::vector<std::string> bus_behaviours{"parked", "overtaking", "overtaken", "oncoming", "stop_and_go"};
  Interval relative_speed_mps{2.0, 10.0};       // speed of a passing bus relative to the rig, m/s
  double occluder_probability = 0.5;            // per bus: a pedestrian, pole, car or van between the sensor and it
  Interval distractors{0, 3};                   // box trucks and vans
  Interval cars{0, 4};                          // other cars
  Interval pedestrians{0, 8};                   // on the pavements
  Interval poles{0, 6};                         // lamp posts at the kerbs
  Interval pavement_m{2.0, 8.0};                // kerb (outermost vehicle side + 0.5 m) to the facades, metres
  std::vector<Interval> building_heights_m{{6.0, 15.0}, {15.0, 40.0}, {30.0, 90.0}};  // height classes of a row
                                                // (low shops, mid-rises, high-rises), one drawn per side, metres
  double open_side_probability = 0.15;          // a side of the street without buildings
  double time_field_probability = 0.7;          // the scans carry the per-point `time` field
  // The receiver's C/N0 fading (ScenarioOptions::cn0_fade_*), drawn from a
  // stream of its own (the scene's other draws do not change with it).
  Interval cn0_fade_sigma_dbhz{0.0, 0.0};       // dB-Hz
  Interval cn0_fade_time_s{5.0, 5.0};           // seconds
  Interval start_gps_tow_s{0.0, 601200.0};      // first epoch, drawn in whole seconds of the week
};

// The route's bounds (ScenarioOptions::Validate): every waypoint within
// kMaxRouteExtent_m of the origin in east and north, the route at most
// kMaxRouteLength_m long (a street scene in the origin's local frame).
inline constexpr double kMaxRouteExtent_m = 20000.0;
inline constexpr double kMaxRouteLength_m = 50000.0;

struct ScenarioOptions {
  std::string name = "scenario";
  std::string source;  // file it was read from ("" when built in code)
  uint64_t seed = 1;   // every random draw derives from it

  // Place and time.
  double origin_lat_deg = 22.3016;    // scenario origin, WGS84 latitude, degrees (Hong Kong)
  double origin_lon_deg = 114.1718;   // degrees
  double ground_height_m = 4.0;       // ellipsoidal height of the street surface, metres
  int start_gps_week = 2002;          // first epoch, GPST week
  double start_gps_tow_s = 302400.0;  // first epoch, GPST seconds of week (receiver time tag)
  double duration_s = 360.0;          // seconds of data
  double gnss_rate_hz = 1.0;          // observation epochs per second

  // Satellites.
  std::string systems = "G,C";  // constellations written to obs.rnx: G, C, E
  std::string nav;              // a real RINEX navigation file; "" builds the synthetic constellation

  // Route (ENU east,north waypoints, metres, within kMaxRouteExtent_m) and the rig moving on it.
  std::vector<Eigen::Vector2d> route{{-100.0, 0.0}, {100.0, 0.0}};
  double rig_along_m = 100.0;        // initial position of the LiDAR along the route, metres
  double rig_lateral_m = 0.0;        // metres left of the route
  double rig_speed_mps = 0.0;        // cruise speed; 0 static
  std::vector<Stop> rig_stops;
  double acceleration_mps2 = 1.5;    // speed changes of the rig and the vehicles, m/s^2
  double lidar_height_m = 1.95;      // LiDAR optical centre above the ground, metres
  Eigen::Vector3d antenna_in_lidar_m{0.0, 0.0, 0.35};  // antenna phase centre in the LiDAR frame, metres
  bool rig_car = true;               // --rig_vehicle=car: the sensors are on a car; none: a static tripod
  double lidar_mount_x_m = 0.0;      // LiDAR ahead of the centre of the car's footprint, metres (0: roof centre;
                                     // beyond half the car's length: on the front bumper)

  // LiDAR (Velodyne HDL-32E model).
  bool lidar = true;                 // write lidar/
  double lidar_rate_hz = 10.0;       // rotation rate, scans per second
  int lidar_keep_every = 10;         // write every n-th scan (10 at 10 Hz: the scan of each 1 Hz epoch)
  double lidar_azimuth_step_deg = 0.2;  // horizontal resolution, degrees
  double lidar_max_range_m = 70.0;   // metres
  double lidar_min_range_m = 1.0;    // closer returns are dropped, metres
  double lidar_noise_m = 0.02;       // 1-sigma range noise, metres
  bool lidar_distortion = true;      // raw scans: every column cast at its own time (false: frozen at the middle)
  bool lidar_clockwise = true;       // --lidar_rotation=cw|ccw seen from above (cw: the azimuth atan2(y, x) falls)
  double lidar_scan_start_azimuth_deg = 180.0;  // azimuth atan2(y, x) where a turn starts, degrees
  bool lidar_time_field = true;      // raw scans carry the per-point `time` field (false: x y z intensity ring)

  // Scene.
  BuildingRowSpec buildings_left, buildings_right;
  std::vector<BuildingSpec> buildings;
  std::vector<VehicleSpec> vehicles;
  std::vector<PointSpec> pedestrians;
  std::vector<PointSpec> poles;
  Eigen::Vector3d bus_size_m{12.8, 2.5, 4.4};  // Hong Kong double-decker, length x width x height
  FamilyOptions family;                         // a randomized family instead of this scene (off by default)

  // Receiver clock and biases.
  double clock_bias_s = 2.5e-4;           // receiver clock at the first epoch, seconds
  double clock_drift_sps = 1.2e-8;        // initial drift, s/s
  double clock_drift_noise_sps = 2.0e-11; // random walk of the drift, s/s per sqrt(s)
  double beidou_isb_m = 12.0;             // BeiDou inter-system bias of the receiver, metres
  double galileo_isb_m = 3.0;             // Galileo inter-system bias, metres

  // Signals.
  double cn0_zenith_dbhz = 48.0;          // LOS C/N0 at the zenith, dB-Hz
  double cn0_horizon_dbhz = 30.0;         // LOS C/N0 at the horizon, dB-Hz
  double cn0_sat_sigma_dbhz = 1.5;        // per-satellite power offset, 1 sigma, dB-Hz
  double cn0_noise_dbhz = 0.7;            // per-epoch C/N0 noise, 1 sigma, dB-Hz
  // Fading of every signal the receiver tracks (foliage, diffraction,
  // the car body, short reflections): per satellite a first-order
  // Gauss-Markov process, stationary sigma and correlation time. 0: none.
  double cn0_fade_sigma_dbhz = 0.0;       // 1 sigma, dB-Hz
  double cn0_fade_time_s = 5.0;           // correlation time, seconds
  double reflection_loss_db = 8.0;        // power lost in a reflection (concrete/glass facade, bus side), dB
  double tracking_threshold_dbhz = 25.0;  // weaker signals are not tracked, dB-Hz
  double min_elevation_deg = 5.0;         // the receiver tracks above this, degrees
  double code_sigma_45_m = 0.6;           // code noise 1 sigma at 45 dB-Hz (scales with 10^((45-C/N0)/20)), metres
  double phase_sigma_m = 0.003;           // carrier-phase noise, metres
  double doppler_sigma_mps = 0.05;        // Doppler noise as range rate, m/s
  double multipath_max_elevation_deg = 20.0;  // LOS multipath below this elevation, degrees
  double multipath_amplitude = 0.5;       // reflected/direct amplitude ratio of LOS multipath
  double correlator_spacing_chips = 0.1;  // early-late spacing of the DLL, chips
  double sisre_m = 0.3;                   // broadcast orbit+clock error on the line of sight, 1 sigma per satellite, metres
  double iono_error_fraction = 0.1;       // true TEC = iono_truth_scale x Klobuchar x (1 + e), e ~ N(0, this)
  double iono_truth_scale = 1.0;          // true TEC over the broadcast model (2-3: a solar-maximum day)
  bool second_frequency = true;           // also write a second code: GPS L2C, Galileo E5a, BeiDou B3I
  double tropo_temperature_c = 28.0;      // true weather for Saastamoinen: sea-level temperature, Celsius
  double tropo_pressure_hpa = 1010.0;     // sea-level pressure, hPa
  double tropo_humidity = 0.8;            // relative humidity, 0..1

  // Line of every flag read from a file (for messages).
  std::map<std::string, int> lines;

  // "" when valid; else "file:line: --flag=...: what is wrong".
  std::string Validate() const;
  // "file:line: " of a flag, "" when it was not read from a file.
  std::string Where(const std::string& flag) const;
  // The effective settings, one "--name=value" a line (written next to the log).
  std::string ToFlags() const;
};

// Reads a scenario file. Unknown flags, malformed values and impossible
// settings (ScenarioOptions::Validate) are errors naming file and line.
Result<ScenarioOptions> ReadScenarioFile(const std::string& path);
// Applies one "--name=value" (or "name=value") line; what reading a file
// does for each line. where is put in front of messages.
Status ApplyScenarioFlag(const std::string& text, const std::string& where, int line, ScenarioOptions* options);

// Default size of a vehicle type (bus: options.bus_size_m), metres.
Eigen::Vector3d VehicleSize(VehicleType type, const ScenarioOptions& options);

}  // namespace skygraph::sim
