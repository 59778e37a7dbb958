// The track formats (apps/nmea_output.cc, kml_output.cc, gpx_output.cc) read
// back by an independent reader, Debian's gpsbabel: a simulated drive
// solved with --formats=pos,csv,nmea,kml,gpx; gpsbabel turns every file into
// unicsv, and the point count, the coordinates (1e-6 deg, unicsv's six
// decimals), the height and the UTC time (GPST - 18 s) must equal the
// .pos; every NMEA sentence's checksum is recomputed; the KML placemarks
// (coloured by 3D error) are counted apart from the track.
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "apps/sim/scenario.h"
#include "apps/sim/simulator.h"
#include "apps/solve_pipeline.h"
#include "core/constants.h"
#include "core/file_util.h"
#include "core/geodesy.h"
#include "core/solution_io.h"
#include "test/support/test_data.h"

namespace skygraph {
namespace {

bool HaveGpsbabel() { return std::system("gpsbabel -V > /dev/null 2>&1") == 0; }

// stdout of a command.
std::string Output(const std::string& cmd) {
  std::string out;
  std::unique_ptr<FILE, int (*)(FILE*)> p(::popen(cmd.c_str(), "r"), ::pclose);
  if (!p) return out;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p.get())) > 0) out.append(buf.data(), n);
  return out;
}

struct Point {
  double lat_deg = 0, lon_deg = 0, height_m = NAN;
  std::string date, time;  // unicsv: 2021/05/17, 02:30:04
};

// gpsbabel's unicsv: a header naming the columns, one row per point.
std::vector<Point> ReadUnicsv(const std::string& text) {
  std::vector<Point> points;
  std::stringstream ss(text);
  std::string line;
  std::vector<std::string> names;
  while (std::getline(ss, line)) {
    const std::vector<std::string> f = SplitFields(line, ',');
    if (names.empty()) {
      names = f;
      continue;
    }
    Point p;
    for (size_t i = 0; i < f.size() && i < names.size(); ++i) {
      if (names[i] == "Latitude") p.lat_deg = std::stod(f[i]);
      if (names[i] == "Longitude") p.lon_deg = std::stod(f[i]);
      if (names[i] == "Altitude") p.height_m = std::stod(f[i]);
      if (names[i] == "Date") p.date = f[i];
      if (names[i] == "Time") p.time = f[i];
    }
    points.push_back(p);
  }
  return points;
}

// Seconds of the day of "hh:mm:ss" and the UTC second of day of a GPS time.
double SecondOfDay(const std::string& hms) {
  int h = 0, m = 0, s = 0;
  std::sscanf(hms.c_str(), "%d:%d:%d", &h, &m, &s);
  return h * 3600.0 + m * 60.0 + s;
}

class TrackFormats : public ::testing::Test {
 protected:
  static std::string Dir() { return ::testing::TempDir() + "/track_formats_" + std::to_string(::getpid()); }
  static void SetUpTestSuite() {
    auto o = sim::ReadScenarioFile(std::string(SKYGRAPH_SOURCE_DIR) + "/config/scenarios/street_dynamic.flags");
    ASSERT_TRUE(o.ok()) << o.message();
    sim::ScenarioOptions s = o.value();
    s.lidar = false;
    s.duration_s = 60;
    auto report = sim::SimulateLog(s, Dir() + "/log");
    ASSERT_TRUE(report.ok()) << report.message();
    SolveConfig c;
    c.obs_path = Dir() + "/log/gnss/obs.rnx";
    c.nav_paths = {Dir() + "/log/gnss/nav.rnx"};
    c.modes = {"wls_esf", "window"};  // a snapshot mode and one with a velocity (RMC speed)
    c.formats = {"pos", "csv", "nmea", "kml", "gpx"};
    auto truth = Truth::ReadCsv(Dir() + "/log/truth.csv");
    ASSERT_TRUE(truth.ok()) << truth.message();
    c.truth = std::make_shared<Truth>(std::move(truth.value()));
    c.out_dir = Dir() + "/out";
    ASSERT_TRUE(MakeDirs(c.out_dir));
    auto summary = RunSolve(c);
    ASSERT_TRUE(summary.ok()) << summary.message();
  }
  // The .pos of a mode as latitude, longitude, height and its time.
  static std::vector<std::pair<Llh, GpsTime>> Pos(const std::string& mode) {
    auto pos = ReadRtklibPos(Dir() + "/out/" + mode + ".pos");
    EXPECT_TRUE(pos.ok()) << pos.message();
    std::vector<std::pair<Llh, GpsTime>> out;
    for (const PosRecord& r : pos.value()) out.emplace_back(EcefToLlh(r.pos_ecef_m), r.time);
    return out;
  }
  static void ExpectSameTrack(const std::string& mode, const std::vector<Point>& points, bool with_time,
                              const std::string& what) {
    const auto pos = Pos(mode);
    ASSERT_GT(pos.size(), 50u);
    ASSERT_EQ(points.size(), pos.size()) << what;
    for (size_t i = 0; i < pos.size(); ++i) {
      const Llh& l = pos[i].first;
      ASSERT_NEAR(points[i].lat_deg, l.lat_rad * kRadToDeg, 1e-6) << what << " point " << i;
      ASSERT_NEAR(points[i].lon_deg, l.lon_rad * kRadToDeg, 1e-6) << what << " point " << i;
      ASSERT_NEAR(points[i].height_m, l.height_m, 0.051) << what << " point " << i;  // unicsv: 0.1 m
      if (with_time) {
        // UTC = GPST - 18 s (2017 on); unicsv writes whole seconds.
        const double utc_s = std::fmod(pos[i].second.tow_s() - 18.0 + kSecondsPerWeek, kSecondsPerDay);
        double d = std::fabs(SecondOfDay(points[i].time) - utc_s);
        d = std::min(d, kSecondsPerDay - d);
        ASSERT_LT(d, 1.0) << what << " point " << i << " time " << points[i].time;
      }
    }
  }
};

TEST_F(TrackFormats, NmeaReadBackByGpsbabelWithValidChecksums) {
  if (!HaveGpsbabel()) GTEST_SKIP() << "gpsbabel not installed (scripts/install_deps.sh installs it)";
  for (const std::string mode : {"wls_esf", "window"}) {
    const std::string path = Dir() + "/out/" + mode + ".nmea";
    std::ifstream in(path);
    std::string line;
    int gga = 0, rmc = 0, gsa = 0, with_speed = 0;
    while (std::getline(in, line)) {
      ASSERT_GE(line.size(), 6u);
      ASSERT_EQ(line.back(), '\r') << "NMEA lines end in CR LF";
      line.pop_back();
      const size_t star = line.find('*');
      ASSERT_EQ(line[0], '$');
      ASSERT_NE(star, std::string::npos) << line;
      unsigned char x = 0;
      for (size_t i = 1; i < star; ++i) x ^= static_cast<unsigned char>(line[i]);
      char cs[3];
      std::snprintf(cs, sizeof(cs), "%02X", x);
      ASSERT_EQ(line.substr(star + 1), cs) << line;
      const std::string type = line.substr(3, 3);
      gga += type == "GGA";
      gsa += type == "GSA";
      if (type == "RMC") {
        ++rmc;
        with_speed += SplitFields(line, ',')[7] != "";
      }
    }
    const size_t epochs = Pos(mode).size();
    EXPECT_EQ(gga, static_cast<int>(epochs)) << mode;
    EXPECT_EQ(rmc, static_cast<int>(epochs)) << mode;
    EXPECT_GE(gsa, static_cast<int>(epochs)) << mode;  // one per constellation used
    EXPECT_EQ(with_speed, mode == "window" ? rmc : 0) << mode << ": RMC speed from the graph's velocity only";
    const std::string text = Output("gpsbabel -t -i nmea -f " + path + " -o unicsv -F - 2>/dev/null");
    ExpectSameTrack(mode, ReadUnicsv(text), true, path);
  }
}

TEST_F(TrackFormats, GpxReadBackByGpsbabel) {
  if (!HaveGpsbabel()) GTEST_SKIP() << "gpsbabel not installed (scripts/install_deps.sh installs it)";
  for (const std::string mode : {"wls_esf", "window"}) {
    const std::string path = Dir() + "/out/" + mode + ".gpx";
    ExpectSameTrack(mode, ReadUnicsv(Output("gpsbabel -t -i gpx -f " + path + " -o unicsv -F - 2>/dev/null")), true, path);
  }
}

TEST_F(TrackFormats, KmlTrackAndErrorPlacemarksReadBackByGpsbabel) {
  if (!HaveGpsbabel()) GTEST_SKIP() << "gpsbabel not installed (scripts/install_deps.sh installs it)";
  for (const std::string mode : {"wls_esf", "window"}) {
    const std::string path = Dir() + "/out/" + mode + ".kml";
    // The LineString is a track (-t); the placemarks are waypoints (-w), counted apart.
    ExpectSameTrack(mode, ReadUnicsv(Output("gpsbabel -t -i kml -f " + path + " -o unicsv -F - 2>/dev/null")), false, path);
    const std::vector<Point> marks = ReadUnicsv(Output("gpsbabel -w -i kml -f " + path + " -o unicsv -F - 2>/dev/null"));
    ExpectSameTrack(mode, marks, true, path + " placemarks");  // the truth covers every epoch of this drive
    // Every placemark is styled by its error bin.
    const std::string kml = ReadWholeFile(path);
    size_t styled = 0;
    for (size_t p = kml.find("<styleUrl>#e"); p != std::string::npos; p = kml.find("<styleUrl>#e", p + 1)) ++styled;
    EXPECT_EQ(styled, marks.size());
  }
}

}  // namespace
}  // namespace skygraph
