// The simulator: its pseudoranges are the exact inverse of the measurement
// model of core/measurement.h (errors off: residual at the truth = receiver
// clock, to a millimetre), Doppler agrees with the pseudorange rate, the
// bus-stop scenario blocks several satellites with a bus, a log is
// byte-identical for the same seed, and the log layout is complete;
// rig.flags carries the car's footprint (none for a tripod) and the turn of
// the raw scans; sim/objects.csv agrees with the points of each scan; the
// C/N0 fading has the sigma and the correlation time it is given.
#include "apps/sim/simulator.h"

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "core/constants.h"
#include "core/measurement.h"
#include "core/rinex_nav.h"
#include "core/rinex_obs.h"
#include "core/solution_io.h"
#include "perception/scan_io.h"
#include "test/support/test_data.h"

namespace skygraph::sim {
namespace {

std::string Config(const std::string& name) { return std::string(SKYGRAPH_SOURCE_DIR) + "/config/scenarios/" + name; }
std::string Out(const std::string& name) { return ::testing::TempDir() + "/sim_" + name; }

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::vector<std::string>> ReadCsv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> row;
    std::stringstream ss(line);
    std::string item;
    while (std::getline(ss, item, ',')) row.push_back(item);
    rows.push_back(row);
  }
  return rows;
}

ScenarioOptions Load(const std::string& name) {
  auto o = ReadScenarioFile(Config(name));
  EXPECT_TRUE(o.ok()) << o.message();
  return o.value();
}

// Every error term off: what remains is geometry, clocks, group delays and
// the atmosphere that the solver models with the same standard weather.
ScenarioOptions Vacuum(ScenarioOptions o) {
  o.sisre_m = 0.0;
  o.iono_error_fraction = 0.0;
  o.code_sigma_45_m = 0.0;
  o.phase_sigma_m = 0.0;
  o.doppler_sigma_mps = 0.0;
  o.multipath_amplitude = 0.0;
  o.clock_drift_noise_sps = 0.0;
  o.beidou_isb_m = 0.0;
  o.galileo_isb_m = 0.0;
  o.tropo_temperature_c = 15.0;
  o.tropo_pressure_hpa = 1013.25;
  o.tropo_humidity = 0.7;
  o.lidar = false;
  return o;
}

TEST(Simulator, PseudorangesInvertTheMeasurementModelExactly) {
  ScenarioOptions o = Vacuum(Load("open_sky.flags"));
  o.duration_s = 30.0;
  o.start_gps_tow_s += 600.0;  // no ephemeris switch (a jump of the af0 quantisation) within the 30 s
  const std::string dir = Out("vacuum");
  auto report = SimulateLog(o, dir);
  ASSERT_TRUE(report.ok()) << report.message();
  NavData nav;
  ASSERT_TRUE(ReadRinexNav(dir + "/gnss/nav.rnx", &nav).ok());
  auto truth = Truth::ReadCsv(dir + "/truth.csv");
  ASSERT_TRUE(truth.ok()) << truth.message();
  auto reader = RinexObsReader::Open(dir + "/gnss/obs.rnx");
  ASSERT_TRUE(reader.ok()) << reader.message();
  const MeasurementOptions mo;  // ICD group delays, Klobuchar, Saastamoinen (standard atmosphere)
  ObsEpoch epoch;
  int k = 0, checked = 0;
  double max_error = 0.0;
  std::map<SatId, std::vector<std::pair<double, double>>> series;  // sat -> (lambda L, -lambda D)
  std::set<GnssSystem> systems;
  while (reader.value()->Next(&epoch)) {
    const double dtr = o.clock_bias_s + o.clock_drift_sps * k / o.gnss_rate_hz;
    Eigen::Vector3d rx;
    ASSERT_TRUE(truth->At(epoch.time - dtr, &rx, 0.01));
    MeasurementSet set = BuildMeasurementSet(epoch, nav, mo);
    UpdateGeometry(rx, nav, mo, &set);
    for (const Measurement& m : set.meas) {
      ASSERT_TRUE(m.Modelled()) << m.sat.ToString() << " " << m.unavailable_detail;
      const double error = m.CorrectedPseudorange() - m.range_m - kSpeedOfLight_mps * dtr;
      max_error = std::max(max_error, std::abs(error));
      ++checked;
      systems.insert(m.sat.system());
      for (const SatObservation& obs : epoch.sats) {
        if (obs.sat == m.sat) {
          series[m.sat].emplace_back(obs.carrier_cycles * kSpeedOfLight_mps / m.frequency_hz,
                                     -m.doppler_hz * kSpeedOfLight_mps / m.frequency_hz);
        }
      }
    }
    ++k;
  }
  EXPECT_EQ(k, 30);
  EXPECT_GT(checked, 30 * 20);
  EXPECT_EQ(systems.size(), 3u);
  std::cout << "vacuum_max_model_error_m: " << max_error << "\n";
  EXPECT_LT(max_error, 1e-3);
  // Doppler is the rate of the carrier phase (1 s differences against the mean of the two Dopplers).
  double max_rate_error = 0.0;
  for (const auto& [sat, s] : series) {
    for (size_t i = 1; i < s.size(); ++i) {
      const double rate = (s[i].first - s[i - 1].first) * o.gnss_rate_hz;
      max_rate_error = std::max(max_rate_error, std::abs(rate - 0.5 * (s[i].second + s[i - 1].second)));
    }
  }
  std::cout << "doppler_vs_phase_rate_max_m_per_s: " << max_rate_error << "\n";
  EXPECT_LT(max_rate_error, 0.005);
}

// The second code (GPS L2C, Galileo E5a, BeiDou B3I) with its group delay and
// the ionosphere scaled by (f1/f2)^2: the ionosphere-free combination of the
// solver inverts it exactly, whatever the true ionosphere (here 2.5 times
// the broadcast model, where Klobuchar leaves metres).
TEST(Simulator, SecondCodeInvertsTheIonosphereFreeModelExactly) {
  ScenarioOptions o = Vacuum(Load("open_sky.flags"));
  o.duration_s = 10.0;
  o.start_gps_tow_s += 600.0;
  o.iono_truth_scale = 2.5;
  const std::string dir = Out("vacuum_dual");
  auto report = SimulateLog(o, dir);
  ASSERT_TRUE(report.ok()) << report.message();
  NavData nav;
  ASSERT_TRUE(ReadRinexNav(dir + "/gnss/nav.rnx", &nav).ok());
  auto truth = Truth::ReadCsv(dir + "/truth.csv");
  ASSERT_TRUE(truth.ok()) << truth.message();
  auto reader = RinexObsReader::Open(dir + "/gnss/obs.rnx");
  ASSERT_TRUE(reader.ok()) << reader.message();
  MeasurementOptions iono_free;
  iono_free.iono = IonoModel::kIonoFree;
  const MeasurementOptions klobuchar;
  ObsEpoch epoch;
  int k = 0, checked = 0;
  double max_if_error = 0.0, max_klobuchar_error = 0.0;
  std::set<std::string> codes;
  while (reader.value()->Next(&epoch)) {
    const double dtr = o.clock_bias_s + o.clock_drift_sps * k / o.gnss_rate_hz;
    Eigen::Vector3d rx;
    ASSERT_TRUE(truth->At(epoch.time - dtr, &rx, 0.01));
    for (const SatObservation& s : epoch.sats) codes.insert(SystemName(s.sat.system()) + std::string(" ") + s.code2);
    MeasurementSet dual = BuildMeasurementSet(epoch, nav, iono_free);
    MeasurementSet single = BuildMeasurementSet(epoch, nav, klobuchar);
    UpdateGeometry(rx, nav, iono_free, &dual);
    UpdateGeometry(rx, nav, klobuchar, &single);
    for (size_t i = 0; i < dual.meas.size(); ++i) {
      const Measurement& m = dual.meas[i];
      ASSERT_TRUE(m.Modelled()) << m.sat.ToString() << " " << m.unavailable_detail;
      max_if_error = std::max(max_if_error, std::abs(m.CorrectedPseudorange() - m.range_m - kSpeedOfLight_mps * dtr));
      const Measurement& s1 = single.meas[i];
      max_klobuchar_error =
          std::max(max_klobuchar_error, std::abs(s1.CorrectedPseudorange() - s1.range_m - kSpeedOfLight_mps * dtr));
      ++checked;
    }
    ++k;
  }
  std::cout << "vacuum_iono_free_max_model_error_m: " << max_if_error << "\n"
            << "vacuum_klobuchar_max_model_error_m (2.5 x model): " << max_klobuchar_error << "\n";
  EXPECT_EQ(codes, (std::set<std::string>{"BeiDou C6I", "GPS C2L", "Galileo C5Q"}));
  EXPECT_GT(checked, 10 * 20);
  EXPECT_LT(max_if_error, 3e-3);  // F14.3 rounding of two codes, amplified by the combination
  EXPECT_GT(max_klobuchar_error, 3.0);
}

TEST(Simulator, DopplerFollowsTheMotionWhileDriving) {
  ScenarioOptions o = Vacuum(Load("street_dynamic.flags"));
  o.duration_s = 20.0;
  const std::string dir = Out("drive");
  auto report = SimulateLog(o, dir);
  ASSERT_TRUE(report.ok()) << report.message();
  auto reader = RinexObsReader::Open(dir + "/gnss/obs.rnx");
  ASSERT_TRUE(reader.ok());
  // Direct signals only: a reflected path may switch facades between epochs.
  std::set<std::string> los;
  for (const auto& row : ReadCsv(dir + "/sim/signals.csv")) {
    if (row[5] == "los") los.insert(row[1] + row[2]);
  }
  ObsEpoch epoch;
  std::map<SatId, std::vector<std::pair<double, double>>> series;
  std::map<SatId, std::vector<bool>> direct;
  std::map<SatId, std::vector<int>> epoch_of;
  char tow[32];
  int k = 0;
  while (reader.value()->Next(&epoch)) {
    std::snprintf(tow, sizeof(tow), "%.3f", epoch.time.tow_s());
    for (const SatObservation& s : epoch.sats) {
      const double lambda = kSpeedOfLight_mps / BandFrequencyHz(s.band);
      series[s.sat].emplace_back(s.carrier_cycles * lambda, -s.doppler_hz * lambda);
      direct[s.sat].push_back(los.count(tow + s.sat.ToString()) > 0);
      epoch_of[s.sat].push_back(k);
    }
    ++k;
  }
  // Carrier phase rate against Doppler, while moving at 6 m/s.
  double max_rate_error = 0.0;
  int pairs = 0;
  for (const auto& [sat, s] : series) {
    for (size_t i = 1; i < s.size(); ++i) {
      if (!direct[sat][i] || !direct[sat][i - 1] || epoch_of[sat][i] != epoch_of[sat][i - 1] + 1) continue;
      const double rate = s[i].first - s[i - 1].first;
      max_rate_error = std::max(max_rate_error, std::abs(rate - 0.5 * (s[i].second + s[i - 1].second)));
      ++pairs;
    }
  }
  std::cout << "driving_doppler_vs_phase_rate_max_m_per_s: " << max_rate_error << " over " << pairs << " pairs\n";
  EXPECT_GT(pairs, 100);
  EXPECT_LT(max_rate_error, 0.05);
  // The rig moved 6 m/s x 19 s along the route.
  const auto truth = ReadCsv(dir + "/truth.csv");
  ASSERT_EQ(truth.size(), 20u);
  const Eigen::Vector3d a = LlhToEcef(Llh{std::stod(truth[0][2]) * kDegToRad, std::stod(truth[0][3]) * kDegToRad, 0});
  const Eigen::Vector3d b =
      LlhToEcef(Llh{std::stod(truth[19][2]) * kDegToRad, std::stod(truth[19][3]) * kDegToRad, 0});
  EXPECT_NEAR((a - b).norm(), 6.0 * 19.0, 0.2);
}

TEST(Simulator, BusStopBlocksSeveralSatellites) {
  ScenarioOptions o = Load("busstop_static.flags");
  o.duration_s = 60.0;
  o.lidar_azimuth_step_deg = 1.0;
  const std::string dir = Out("busstop");
  auto report = SimulateLog(o, dir);
  ASSERT_TRUE(report.ok()) << report.message();
  std::cout << "busstop_60s: " << report->Summary() << "\n";
  const auto blocked = ReadCsv(dir + "/blocked.csv");
  ASSERT_FALSE(blocked.empty());
  std::map<std::string, std::set<std::string>> per_epoch;
  std::set<std::string> sats;
  for (const auto& row : blocked) {
    ASSERT_EQ(row.size(), 3u);
    per_epoch[row[1]].insert(row[2]);
    sats.insert(row[2]);
  }
  EXPECT_EQ(per_epoch.size(), 60u);  // the bus stands there the whole time
  for (const auto& [t, s] : per_epoch) EXPECT_GE(s.size(), 2u) << t;
  EXPECT_GE(sats.size(), 3u);
  // Blocked satellites are tracked (via the facade across the street), with the excess of the
  // mirror geometry: tens of metres at most, and weaker than the direct signals.
  int nlos_rows = 0;
  for (const auto& row : ReadCsv(dir + "/sim/signals.csv")) {
    if (row[5] != "nlos_bus") continue;
    ++nlos_rows;
    EXPECT_TRUE(per_epoch[row[1]].count(row[2])) << row[1] << " " << row[2];
    const double excess = std::stod(row[8]);
    EXPECT_GT(excess, 1.0);
    EXPECT_LT(excess, 2.0 * 40.0);
    EXPECT_LT(std::stod(row[10]), 45.0);  // below the paper's SNR threshold
  }
  EXPECT_EQ(nlos_rows, static_cast<int>(blocked.size()));
  EXPECT_EQ(report->nlos_bus, nlos_rows);
  // The log layout of ../shared/docs/log_format.md.
  for (const char* f : {"/gnss/obs.rnx", "/gnss/nav.rnx", "/lidar/index.csv", "/rig.flags", "/pose.csv", "/truth.csv",
                        "/blocked.csv"}) {
    EXPECT_FALSE(ReadAll(dir + f).empty()) << f;
  }
  const auto index = ReadCsv(dir + "/lidar/index.csv");
  EXPECT_EQ(index.size(), 60u);
  const std::string pcd = ReadAll(dir + "/lidar/" + index[0][2]);
  EXPECT_EQ(pcd.rfind("# .PCD v0.7", 0), 0u);
  EXPECT_NE(pcd.find("FIELDS x y z intensity ring time\n"), std::string::npos);
  EXPECT_NE(pcd.find("DATA binary\n"), std::string::npos);
  EXPECT_NE(ReadAll(dir + "/rig.flags").find("--antenna_in_lidar_m=0.0000,0.0000,0.3500"), std::string::npos);
}

// The C/N0 of the direct signals about their elevation model, per
// satellite less its mean (the per-satellite offset): its standard
// deviation and lag-1 correlation over an open-sky log.
struct FadeStats {
  double sigma = 0.0, lag1 = 0.0;
  int n = 0;
};
FadeStats DirectCn0Fading(const ScenarioOptions& o, const std::string& dir) {
  EXPECT_TRUE(SimulateLog(o, dir).ok());
  std::map<std::string, std::map<double, double>> by_sat;  // sat -> tow -> C/N0 less the elevation model
  for (const auto& row : ReadCsv(dir + "/sim/signals.csv")) {
    if (row[5] != "los") continue;
    const double sin_el = std::sin(std::stod(row[4]) * kDegToRad);
    by_sat[row[2]][std::stod(row[1])] =
        std::stod(row[10]) - (o.cn0_horizon_dbhz + (o.cn0_zenith_dbhz - o.cn0_horizon_dbhz) * std::sqrt(sin_el));
  }
  double ss = 0.0, lag = 0.0;
  int n = 0, pairs = 0;
  for (auto& [sat, series] : by_sat) {
    if (series.size() < 100) continue;
    double mean = 0.0;
    for (const auto& [t, x] : series) mean += x / series.size();
    for (const auto& [t, x] : series) {
      ss += (x - mean) * (x - mean);
      ++n;
      const auto next = series.find(t + 1.0);
      if (next != series.end()) {
        lag += (x - mean) * (next->second - mean);
        ++pairs;
      }
    }
  }
  FadeStats f;
  f.n = n;
  if (n > 0 && pairs > 0) {
    f.sigma = std::sqrt(ss / n);
    f.lag1 = (lag / pairs) / (ss / n);
  }
  return f;
}

TEST(Simulator, Cn0FadingHasItsSigmaAndCorrelationTime) {
  ScenarioOptions o = Vacuum(Load("open_sky.flags"));
  o.duration_s = 900.0;
  const FadeStats none = DirectCn0Fading(o, Out("fade_none"));
  ASSERT_GT(none.n, 3000);
  // Per-epoch noise only (0.7 dB-Hz) and the 0.25 dB-Hz rounding: no memory.
  EXPECT_NEAR(none.sigma, std::hypot(o.cn0_noise_dbhz, 0.25 / std::sqrt(12.0)), 0.05);
  EXPECT_NEAR(none.lag1, 0.0, 0.06);
  o.cn0_fade_sigma_dbhz = 4.0;
  o.cn0_fade_time_s = 5.0;
  const FadeStats fade = DirectCn0Fading(o, Out("fade_4db"));
  const double total2 = 16.0 + o.cn0_noise_dbhz * o.cn0_noise_dbhz;
  EXPECT_NEAR(fade.sigma, std::sqrt(total2), 0.3);
  EXPECT_NEAR(fade.lag1, 16.0 * std::exp(-1.0 / 5.0) / total2, 0.06);
}

TEST(Simulator, SameSeedSameBytesOtherSeedOtherNoise) {
  ScenarioOptions o = Load("busstop_static.flags");
  o.duration_s = 20.0;
  o.lidar_azimuth_step_deg = 2.0;
  ASSERT_TRUE(SimulateLog(o, Out("det_a")).ok());
  ASSERT_TRUE(SimulateLog(o, Out("det_b")).ok());
  for (const char* f : {"/gnss/obs.rnx", "/gnss/nav.rnx", "/blocked.csv", "/truth.csv", "/lidar/000100.pcd",
                        "/sim/signals.csv"}) {
    const std::string a = ReadAll(Out("det_a") + f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_EQ(a, ReadAll(Out("det_b") + f)) << f;
  }
  o.seed += 1;
  ASSERT_TRUE(SimulateLog(o, Out("det_c")).ok());
  EXPECT_NE(ReadAll(Out("det_a") + "/gnss/obs.rnx"), ReadAll(Out("det_c") + "/gnss/obs.rnx"));
}

TEST(Simulator, StaticSixMinuteLog) {
  ScenarioOptions o = Load("busstop_static.flags");  // 360 s, 0.2 deg LiDAR
  auto report = SimulateLog(o, Out("busstop_full"));
  ASSERT_TRUE(report.ok()) << report.message();
  std::cout << "busstop_full: " << report->Summary() << "\n";  // includes the time it took (not asserted)
  EXPECT_EQ(report->epochs, 360);
  EXPECT_EQ(report->scans, 360);
}

TEST(Simulator, RigFlagsCarryTheEgoBoxAndTheTurn) {
  ScenarioOptions o = Load("busstop_static.flags");
  o.duration_s = 2.0;
  o.lidar_azimuth_step_deg = 2.0;
  ASSERT_TRUE(SimulateLog(o, Out("rig_car")).ok());
  const std::string car = ReadAll(Out("rig_car") + "/rig.flags");
  // The 4.6 x 1.8 x 1.5 m car under the LiDAR (1.95 m up), grown by 0.1 m;
  // the bus's near face is 2.6 m to the left, outside it.
  EXPECT_NE(car.find("--ego_box_m=-2.400,-1.000,-1.900,2.400,1.000,-0.350\n"), std::string::npos) << car;
  EXPECT_NE(car.find("--lidar_rate_hz=10\n"), std::string::npos) << car;
  EXPECT_NE(car.find("--lidar_rotation=cw\n"), std::string::npos) << car;
  EXPECT_NE(car.find("--lidar_scan_start_azimuth_deg=180\n"), std::string::npos) << car;
  EXPECT_NE(car.find("--antenna_in_lidar_m=0.0000,0.0000,0.3500\n"), std::string::npos) << car;
  // A LiDAR on the front bumper: the car is behind the sensor.
  o.lidar_mount_x_m = 2.45;
  o.lidar_height_m = 0.9;
  o.antenna_in_lidar_m = Eigen::Vector3d(-2.45, 0.0, 0.65);
  ASSERT_TRUE(SimulateLog(o, Out("rig_bumper")).ok());
  EXPECT_NE(ReadAll(Out("rig_bumper") + "/rig.flags").find("--ego_box_m=-4.850,-1.000,-0.850,-0.050,1.000,0.700\n"),
            std::string::npos)
      << ReadAll(Out("rig_bumper") + "/rig.flags");
  // A tripod: no vehicle, no footprint; frozen scans: no turn and no time field.
  o = Load("busstop_static.flags");
  o.duration_s = 2.0;
  o.lidar_azimuth_step_deg = 2.0;
  o.rig_car = false;
  o.lidar_distortion = false;
  ASSERT_TRUE(SimulateLog(o, Out("rig_tripod")).ok());
  const std::string tripod = ReadAll(Out("rig_tripod") + "/rig.flags");
  EXPECT_EQ(tripod.find("--ego_box_m"), std::string::npos) << tripod;
  EXPECT_EQ(tripod.find("--lidar_rotation"), std::string::npos) << tripod;
  EXPECT_NE(tripod.find("--lidar_rate_hz=10\n"), std::string::npos) << tripod;
  EXPECT_NE(ReadAll(Out("rig_tripod") + "/lidar/000000.pcd").find("FIELDS x y z intensity ring\n"), std::string::npos);
  // A tripod cannot drive, a roof LiDAR cannot sit below the roof.
  o.rig_speed_mps = 3.0;
  EXPECT_NE(o.Validate().find("a tripod (--rig_vehicle=none) is static"), std::string::npos) << o.Validate();
  o = Load("busstop_static.flags");
  o.lidar_height_m = 1.2;
  EXPECT_NE(o.Validate().find("less than 0.2 m above the car's 1.5 m roof"), std::string::npos) << o.Validate();
}

TEST(Simulator, ObjectsCsvAgreesWithThePoints) {
  // A parked bus beside a parked car with a pedestrian between them, a box
  // truck driving past at 8 m/s in the next lane; no range noise.
  ScenarioOptions o;
  o.route = {{-200.0, 0.0}, {400.0, 0.0}};
  o.rig_along_m = 200.0;
  o.rig_lateral_m = 2.0;
  o.duration_s = 3.0;
  o.systems = "G";
  o.lidar_keep_every = 1;
  o.lidar_azimuth_step_deg = 0.5;
  o.lidar_noise_m = 0.0;
  o.vehicles.push_back(VehicleSpec{VehicleType::kBus, 204.0, 5.9, 0.0, {}, 0});
  o.vehicles.push_back(VehicleSpec{VehicleType::kTruck, 170.0, -2.0, 8.0, {}, 0});
  o.pedestrians.push_back(PointSpec{204.0, 3.6, 0});
  const std::string dir = Out("objects");
  ASSERT_TRUE(SimulateLog(o, dir).ok());
  const auto rows = ReadCsv(dir + "/sim/objects.csv");
  ASSERT_EQ(rows.size(), 60u);  // 30 scans x (bus, truck)
  int checked = 0;
  for (const auto& row : rows) {
    ASSERT_EQ(row.size(), 19u);
    auto scan = perception::ReadScan(dir + "/lidar/" + row[0]);
    ASSERT_TRUE(scan.ok()) << scan.message();
    ASSERT_EQ(scan->time_s.size(), scan->points.size());
    const double cx = std::stod(row[5]), cy = std::stod(row[6]), cz = std::stod(row[7]);
    const double half_l = 0.5 * std::stod(row[9]), half_w = 0.5 * std::stod(row[10]), half_h = 0.5 * std::stod(row[11]);
    EXPECT_DOUBLE_EQ(std::stod(row[8]), 0.0);  // parallel to the street, which the car faces
    const bool truck = row[4] == "truck";
    const double v = truck ? 8.0 : 0.0;  // the rig is parked: the truck moves +x in the LiDAR frame
    // Points inside the true box at each point's own time (5 cm margin).
    // Their extent along the box (moved back to the index time) and their highest point above the road.
    int inside = 0;
    double a_lo = 1e9, a_hi = -1e9, top = -1e9;
    for (size_t i = 0; i < scan->points.size(); ++i) {
      const Eigen::Vector3f& p = scan->points[i];
      const double a = p.x() - (cx + v * scan->time_s[i]);
      if (std::abs(a) < half_l + 0.05 && std::abs(p.y() - cy) < half_w + 0.05 && std::abs(p.z() - cz) < half_h + 0.05) {
        ++inside;
        a_lo = std::min(a_lo, a);
        a_hi = std::max(a_hi, a);
        top = std::max(top, p.z() + o.lidar_height_m);
      }
    }
    EXPECT_EQ(std::stoi(row[12]), inside) << row[0] << " " << row[4];
    ASSERT_GT(inside, 0);
    EXPECT_NEAR(std::stod(row[17]), a_hi - a_lo, 0.011) << row[0] << " " << row[4];  // written with 2 decimals
    EXPECT_NEAR(std::stod(row[18]), top, 0.011) << row[0] << " " << row[4];
    EXPECT_LT(std::stod(row[17]), 2.0 * half_l + 1e-9);
    EXPECT_LT(std::stod(row[18]), cz + half_h + o.lidar_height_m + 1e-9);
    EXPECT_EQ(row[14], truck ? "1" : "0");
    if (!truck) {
      EXPECT_NEAR(std::stod(row[13]), 5.9 - 1.25 - 2.0, 1e-3);  // the bus's near face
      EXPECT_GT(std::stod(row[15]), 0.005);                      // partly behind the pedestrian
      EXPECT_EQ(row[16], "0");                                   // seen from the side
    } else {
      // Behind the car: seen end-on 30 m back, from the side 6 m back.
      const double a = -cx;  // the sensor ahead of the truck's centre
      if (a > 20.0) {
        EXPECT_EQ(row[16], "1") << row[0];
      }
      if (a < 7.0) {
        EXPECT_EQ(row[16], "0") << row[0];
      }
      EXPECT_NEAR(std::stod(row[15]), 0.0, 1e-9) << row[0];  // nothing between
    }
    ++checked;
  }
  EXPECT_EQ(checked, 60);
  EXPECT_GT(std::stoi(rows.front()[12]), 300);
}

TEST(Simulator, RealNavigationFileInsteadOfTheSyntheticConstellation) {
  SKYGRAPH_REQUIRE_DATA("gnss/esbc_mgex_20200625/ESBC00DNK_R_20201770000_01D_MN.rnx");
  ScenarioOptions o = Load("open_sky.flags");
  o.nav = testing::SharedData("gnss/esbc_mgex_20200625/ESBC00DNK_R_20201770000_01D_MN.rnx");
  o.duration_s = 30.0;
  o.lidar = false;
  // The scenario's default start is outside the file: a clear message.
  auto outside = SimulateLog(o, Out("realnav_outside"));
  ASSERT_FALSE(outside.ok());
  EXPECT_NE(outside.message().find("usable ephemeris at the scenario start"), std::string::npos) << outside.message();
  // Inside its span (2020-06-25 12:00 GPST): every epoch has signals, and the
  // written nav file holds the real ephemerides.
  o.start_gps_week = 2111;
  o.start_gps_tow_s = 388800.0;
  auto report = SimulateLog(o, Out("realnav"));
  ASSERT_TRUE(report.ok()) << report.message();
  EXPECT_EQ(report->epochs, 30);
  EXPECT_GT(report->satellite_epochs, 30 * 12);
  NavData nav;
  ASSERT_TRUE(ReadRinexNav(Out("realnav") + "/gnss/nav.rnx", &nav).ok());
  NavData source;
  ASSERT_TRUE(ReadRinexNav(o.nav, &source).ok());
  const SatId g = SatId(GnssSystem::kGps, 10);
  ASSERT_FALSE(nav.kepler(g).empty());
  ASSERT_FALSE(source.kepler(g).empty());
  EXPECT_NEAR(nav.kepler(g).front().sqrt_a_sqrtm, source.kepler(g).front().sqrt_a_sqrtm, 1e-9);
}

}  // namespace
}  // namespace skygraph::sim
