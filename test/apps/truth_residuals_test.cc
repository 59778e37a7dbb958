// scripts/truth_residuals.py (docs/factor_graph.md, "What bounds the HK
// drive") on a simulated log, whose truth and NLOS are known exactly: a
// 90 s bus stop with a bus blocking satellites, solved by ls with --sat_csv
// (about 20 m off, so moving each residual to the truth is what is tested:
// with the sign of that move flipped, 634 of 975 clean satellite-epochs are
// marked and 132 of 269 delayed ones). The oracle marks (|residual at the truth| > 5 m) must hold
// nearly every used satellite-epoch that the simulator delayed by more than
// 15 m, and almost none whose simulated error is under 2 m. A missing input
// stops the script with a message naming the file. --cn0_fading measures
// the simulator's C/N0 fading back: none on the plain log (0.7 dB of noise
// within a pass, no memory), sigma 4 dB and 5 s on a log simulated with it;
// there, --cn0_pseudorange_m takes most of the weak direct signals out of
// the possible-bus rule's marks, and few of the reflected ones.
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/file_util.h"

namespace {

namespace fs = std::filesystem;

const std::string kBin = std::string(SKYGRAPH_BINARY_DIR) + "/apps/";
const std::string kScript = std::string(SKYGRAPH_SOURCE_DIR) + "/scripts/truth_residuals.py";

int Shell(const std::string& command, const std::string& log) {
  const int status = std::system((command + " > " + log + " 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Every row of a CSV file, fields as core/file_util's SplitFields gives them (empty ones kept).
std::vector<std::vector<std::string>> ReadCsv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) rows.push_back(skygraph::SplitFields(line, ','));
  return rows;
}

int Column(const std::vector<std::string>& header, const std::string& name) {
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  ADD_FAILURE() << "no column " << name;
  return 0;
}

TEST(TruthResiduals, OracleMarksAreTheSimulatedDelays) {
  const std::string dir = ::testing::TempDir() + "/truth_residuals";
  const std::string log = dir + "/log", out = dir + "/out", marks = dir + "/marks.csv";
  fs::remove_all(dir);
  fs::create_directories(dir);
  ASSERT_EQ(Shell(kBin + "skygraph_simulate --scenario=" + std::string(SKYGRAPH_SOURCE_DIR) +
                    "/config/scenarios/busstop_static.flags --set='duration_s=90|lidar=false' --out=" + log,
                dir + "/simulate.txt"),
            0)
      << skygraph::ReadWholeFile(dir + "/simulate.txt");
  ASSERT_EQ(Shell(kBin + "skygraph_solve --log=" + log + " --modes=ls --sat_csv=true --quiet --out=" + out,
                dir + "/solve.txt"),
            0)
      << skygraph::ReadWholeFile(dir + "/solve.txt");
  ASSERT_EQ(Shell("python3 " + kScript + " " + out + " ls --oracle_m=5 --write=" + marks, dir + "/script.txt"), 0)
      << skygraph::ReadWholeFile(dir + "/script.txt");
  const std::string printed = skygraph::ReadWholeFile(dir + "/script.txt");
  EXPECT_NE(printed.find("ls up error: mean"), std::string::npos) << printed;
  EXPECT_NE(printed.find("clean mean"), std::string::npos) << printed;

  std::set<std::string> marked;  // "tow,sat"
  const auto mark_rows = ReadCsv(marks);
  ASSERT_FALSE(mark_rows.empty());
  EXPECT_EQ(mark_rows[0], (std::vector<std::string>{"gps_week", "gps_tow_s", "sat"}));
  for (size_t i = 1; i < mark_rows.size(); ++i) marked.insert(mark_rows[i][1] + "," + mark_rows[i][2]);
  std::set<std::string> used;
  const auto sats = ReadCsv(out + "/ls_sats.csv");
  ASSERT_GT(sats.size(), 1u);
  const int s_tow = Column(sats[0], "gps_tow_s"), s_sat = Column(sats[0], "sat"), s_used = Column(sats[0], "used");
  for (size_t i = 1; i < sats.size(); ++i) {
    if (sats[i][s_used] == "1") used.insert(sats[i][s_tow] + "," + sats[i][s_sat]);
  }
  const auto signals = ReadCsv(log + "/sim/signals.csv");
  ASSERT_GT(signals.size(), 1u);
  const int g_tow = Column(signals[0], "gps_tow_s"), g_sat = Column(signals[0], "sat"),
            g_err = Column(signals[0], "pseudorange_error_m");
  int delayed = 0, delayed_marked = 0, clean = 0, clean_marked = 0;
  for (size_t i = 1; i < signals.size(); ++i) {
    const auto& r = signals[i];
    if (r.size() <= static_cast<size_t>(g_err) || r[g_err].empty()) continue;
    const std::string key = r[g_tow] + "," + r[g_sat];
    if (!used.count(key)) continue;
    const double e = std::stod(r[g_err]);
    if (e > 15.0) {
      ++delayed;
      delayed_marked += marked.count(key);
    } else if (std::abs(e) < 2.0) {
      ++clean;
      clean_marked += marked.count(key);
    }
  }
  std::printf("oracle marks: %d of %d used satellite-epochs delayed > 15 m, %d of %d within 2 m\n", delayed_marked,
              delayed, clean_marked, clean);
  ASSERT_GT(delayed, 20) << "the scene has no bus NLOS to find";
  EXPECT_GE(delayed_marked, 0.95 * delayed);
  EXPECT_LE(clean_marked, 0.05 * clean);

  // --cn0_rule: in the simulator a reflection loses 8 dB and a direct signal
  // spreads by 1.65 dB, so the possible-bus rule calls most reflected
  // signals weak (193 of 254 here) and almost no direct one (0 of 945).
  ASSERT_EQ(Shell("python3 " + kScript + " " + out + " ls --cn0_rule", dir + "/rule.txt"), 0)
      << skygraph::ReadWholeFile(dir + "/rule.txt");
  const std::string rule = skygraph::ReadWholeFile(dir + "/rule.txt");
  const auto fraction = [&](const std::string& row) {
    const size_t at = rule.find(row);
    if (at == std::string::npos) return -1.0;
    const size_t end = rule.find('\n', at);
    const std::string line = rule.substr(at, end - at);
    return std::stod(line.substr(line.find_last_of(' ') + 1));
  };
  const double direct = fraction("|r| < 3 m (direct)"), reflected = fraction("r > 15 m (reflected)");
  EXPECT_GE(direct, 0.0) << rule;
  EXPECT_LE(direct, 0.05) << rule;
  EXPECT_GE(reflected, 0.6) << rule;

  // --cn0_fading: the within-pass spread and its 1 s correlation.
  const auto fading = [&](const std::string& solved, const std::string& name, double* within, double* lag1) {
    ASSERT_EQ(Shell("python3 " + kScript + " " + solved + " ls --cn0_fading", dir + "/" + name), 0)
        << skygraph::ReadWholeFile(dir + "/" + name);
    const std::string text = skygraph::ReadWholeFile(dir + "/" + name);
    const size_t w = text.find("within a pass std "), c = text.find("correlation at  1 s: ");
    ASSERT_NE(w, std::string::npos) << text;
    ASSERT_NE(c, std::string::npos) << text;
    *within = std::stod(text.substr(w + 18));
    *lag1 = std::stod(text.substr(c + 21));
  };
  double within = 0.0, lag1 = 0.0;
  fading(out, "fading_none.txt", &within, &lag1);
  EXPECT_NEAR(within, 0.7, 0.15);
  EXPECT_NEAR(lag1, 0.0, 0.1);
  const std::string faded = dir + "/faded", faded_out = dir + "/faded_out";
  ASSERT_EQ(Shell(kBin + "skygraph_simulate --scenario=" + std::string(SKYGRAPH_SOURCE_DIR) +
                    "/config/scenarios/busstop_static.flags --set='duration_s=180|lidar=false|cn0_fade_sigma_dbhz=4|"
                    "cn0_fade_time_s=5' --out=" + faded,
                dir + "/simulate_faded.txt"),
            0)
      << skygraph::ReadWholeFile(dir + "/simulate_faded.txt");
  ASSERT_EQ(Shell(kBin + "skygraph_solve --log=" + faded + " --modes=ls --sat_csv=true --quiet --out=" + faded_out,
                dir + "/solve_faded.txt"),
            0);
  fading(faded_out, "fading_4db.txt", &within, &lag1);
  // --cn0_pseudorange_m: with the fading, the C/N0 rule calls about three in
  // ten direct signals weak (590 of 1929); tested against the fix of the
  // others, few of them are 4 m late (54), and most reflected ones stay (395
  // of 405 weak).
  ASSERT_EQ(Shell("python3 " + kScript + " " + faded_out + " ls --cn0_rule --cn0_pseudorange_m=4", dir + "/late.txt"),
            0)
      << skygraph::ReadWholeFile(dir + "/late.txt");
  const std::string late = skygraph::ReadWholeFile(dir + "/late.txt");
  const size_t second = late.find("late against the fix of the others");
  ASSERT_NE(second, std::string::npos) << late;
  const auto fields = [&](const std::string& row, size_t from) {  // the numbers after a row's label
    const size_t at = late.find(row, from);
    std::vector<double> v;
    if (at == std::string::npos) return v;
    std::istringstream line(late.substr(at + row.size(), late.find('\n', at) - at - row.size()));
    for (double x; line >> x;) v.push_back(x);
    return v;
  };
  const auto direct_weak = fields("|r| < 3 m (direct)", 0), direct_late = fields("|r| < 3 m (direct)", second);
  const auto reflected_weak = fields("r > 15 m (reflected)", 0),
             reflected_late = fields("r > 15 m (reflected)", second);
  ASSERT_EQ(direct_weak.size(), 3u) << late;
  ASSERT_EQ(direct_late.size(), 5u) << late;
  ASSERT_EQ(reflected_weak.size(), 3u) << late;
  ASSERT_EQ(reflected_late.size(), 5u) << late;
  EXPECT_GE(direct_weak[2], 0.2) << late;  // the fading makes the C/N0 rule call many direct signals weak
  EXPECT_LE(direct_late[2], direct_weak[2] / 4) << late;
  EXPECT_GE(reflected_late[1], 0.9 * reflected_weak[1]) << late;
  EXPECT_GE(direct_late[3], 0.9 * direct_weak[1]) << "nearly every weak signal tested: " << late;
  // Less the part of the fade that each pass's mean takes along, about sigma^2 2 tau / T.
  EXPECT_NEAR(within, std::sqrt(16.0 * (1.0 - 2.0 * 5.0 / 180.0) + 0.49), 0.5);
  EXPECT_NEAR(lag1, 16.0 * std::exp(-0.2) / (16.0 + 0.49), 0.1);

  // A run without --sat_csv: the script names the missing file and fails.
  fs::remove(out + "/ls_sats.csv");
  EXPECT_NE(Shell("python3 " + kScript + " " + out + " ls", dir + "/missing.txt"), 0);
  EXPECT_NE(skygraph::ReadWholeFile(dir + "/missing.txt").find(out + "/ls_sats.csv: no such file"), std::string::npos)
      << skygraph::ReadWholeFile(dir + "/missing.txt");
}

}  // namespace

// scripts/geoid_height.py (docs/factor_graph.md, "What bounds the HK drive")
// on a grid of known values: a 2 x 2 degree GTX grid whose undulation is
// 10 lat + lon (metres, degrees), so bilinear interpolation is exact; a
// solve epoch file and a headerless truth file at three epochs.
TEST(GeoidHeight, HeightsAboveAGridOfKnownUndulations) {
  const fs::path dir = fs::path(::testing::TempDir()) / "geoid_height";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string grid = (dir / "plane.gtx").string();
  {
    std::ofstream g(grid, std::ios::binary);
    const auto be = [&](const void* p, size_t n) {
      const unsigned char* b = static_cast<const unsigned char*>(p);
      for (size_t i = 0; i < n; ++i) g.put(static_cast<char>(b[n - 1 - i]));
    };
    const double header[4] = {20.0, 113.0, 1.0, 1.0};  // lower-left lat, lon, steps (degrees)
    for (double h : header) be(&h, 8);
    const int32_t rows = 3, cols = 3;
    be(&rows, 4);
    be(&cols, 4);
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < cols; ++j) {
        const float n = static_cast<float>(10.0 * (20.0 + i) + (113.0 + j) - 313.0);  // 0 at the corner
        be(&n, 4);
      }
    }
  }
  // Latitude 21.5, longitude 114.25: N = 10 * 1.5 + 1.25 = 16.25 m.
  std::ofstream(dir / "fgo.csv") << "gps_week,gps_tow_s,usable,lat_deg,lon_deg,height_m\n"
                                 << "2051,100.000,1,21.5,114.25,20.25\n"
                                 << "2051,101.000,1,21.5,114.25,21.25\n"
                                 << "2051,102.000,0,21.5,114.25,999\n"  // not usable: left out
                                 << "2051,500.000,1,21.5,114.25,99\n";  // outside the truth's span
  std::ofstream(dir / "truth.csv") << "2051,100,21.5,114.25,23.25\n2051,101,21.5,114.25,24.25\n2051,102,21.5,114.25,25.25\n";
  const std::string script = std::string(SKYGRAPH_SOURCE_DIR) + "/scripts/geoid_height.py";
  const std::string log = (dir / "out.txt").string();
  ASSERT_EQ(Shell("python3 " + script + " --grid=" + grid + " --truth=" + (dir / "truth.csv").string() + " " +
                      (dir / "fgo.csv").string(),
                  log),
            0)
      << skygraph::ReadWholeFile(log);
  const std::string out = skygraph::ReadWholeFile(log);
  // The truth: H 7, 8, 9 (median 8); the run over the truth's span: two epochs, H 4 and 5 (median 4.5), each 3 m
  // below the truth.
  EXPECT_TRUE(std::regex_search(out, std::regex(R"(truth\.csv +3 +16\.25 +8\.00 +7\.00 +9\.00 *\n)"))) << out;
  EXPECT_TRUE(std::regex_search(out, std::regex(R"(fgo\.csv +2 +16\.25 +4\.50 +4\.00 +5\.00 +-3\.00\n)"))) << out;
  // A missing grid stops the script with a message naming it.
  EXPECT_NE(Shell("python3 " + script + " --grid=" + (dir / "none.gtx").string() + " " + (dir / "fgo.csv").string(), log),
            0);
  EXPECT_NE(skygraph::ReadWholeFile(log).find("none.gtx: no geoid grid"), std::string::npos);
}
