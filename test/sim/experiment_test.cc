// skygraph_experiment end to end on a short bus-stop log: it simulates,
// solves every mode, writes summary.json / table.txt / experiment.json, the
// NLOS marks of both LiDAR methods reach precision and recall 0.9 against
// blocked.csv, NLOS exclusion (LiDAR marks, and blocked.csv as an oracle)
// beats wls_esf, and a second run reuses the log; the Monte-Carlo flag file
// runs on a subset of its seeds (--seeds) and writes its tables.
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// NLOS precision and recall of a mode from table.txt (last two columns); -1 when absent.
std::pair<double, double> PrecisionRecall(const std::string& table, const std::string& mode) {
  std::stringstream ss(table);
  std::string line;
  while (std::getline(ss, line)) {
    std::stringstream ls(line);
    std::vector<std::string> f;
    std::string x;
    while (ls >> x) f.push_back(x);
    if (f.size() == 9 && f[0] == mode && f[7] != "-") return {std::stod(f[7]), std::stod(f[8])};
  }
  return {-1.0, -1.0};
}

// Mean 3D error of a mode from table.txt (third column).
double MeanError(const std::string& table, const std::string& mode) {
  std::stringstream ss(table);
  std::string line;
  while (std::getline(ss, line)) {
    std::stringstream ls(line);
    std::string name;
    double avail = 0.0, mean = 0.0;
    if (ls >> name >> avail >> mean && name == mode) return mean;
  }
  return -1.0;
}

TEST(Experiment, BusStopTableAndOutputs) {
  const std::string out = ::testing::TempDir() + "/experiment_busstop";
  const std::string cmd = std::string(SKYGRAPH_BINARY_DIR) + "/apps/skygraph_experiment --flagfile=" +
                          SKYGRAPH_SOURCE_DIR + "/config/experiments/busstop.flags --scenario=" + SKYGRAPH_SOURCE_DIR +
                          "/config/scenarios/busstop_static.flags --set=\"duration_s=60|lidar_azimuth_step_deg=1\" --out=" +
                          out + " > " + out + ".stdout 2>&1";
  ASSERT_EQ(std::system(("rm -rf " + out).c_str()), 0);
  ASSERT_EQ(std::system(cmd.c_str()), 0) << ReadAll(out + ".stdout");
  const std::string table = ReadAll(out + "/table.txt");
  for (const char* mode : {"ls", "ls_esf", "wls_esf", "wls_esf_ne_paper", "wls_esf_ne_geometric", "wls_esf_ne_oracle"}) {
    EXPECT_GE(MeanError(table, mode), 0.0) << mode << " missing in\n" << table;
  }
  EXPECT_NE(table.find("bus-blocked satellite-epochs (blocked.csv) 180"), std::string::npos) << table;
  EXPECT_LT(MeanError(table, "wls_esf_ne_oracle"), 0.7 * MeanError(table, "wls_esf")) << table;
  // The LiDAR marks of both methods (perception/) against blocked.csv (issue 4: at least 0.9).
  for (const char* mode : {"wls_esf_ne_paper", "wls_esf_ne_geometric"}) {
    const auto [precision, recall] = PrecisionRecall(table, mode);
    EXPECT_GE(precision, 0.9) << mode << "\n" << table;
    EXPECT_GE(recall, 0.9) << mode << "\n" << table;
    EXPECT_LT(MeanError(table, mode), 0.7 * MeanError(table, "wls_esf")) << mode << "\n" << table;
  }
  const auto summary = nlohmann::json::parse(ReadAll(out + "/summary.json"));
  ASSERT_TRUE(summary["modes"].contains("wls_esf_ne_oracle")) << summary.dump(2);
  for (const auto& [mode, m] : summary["modes"].items()) EXPECT_EQ(m["availability"].get<double>(), 1.0) << mode;
  EXPECT_EQ(summary["settings"]["perception"]["bus_size_m"], "12.8,2.5,4.4");
  const auto experiment = nlohmann::json::parse(ReadAll(out + "/experiment.json"));
  EXPECT_EQ(experiment["blocked_satellite_epochs"].get<int>(), 180);
  EXPECT_EQ(experiment["rows"].size(), summary["modes"].size());
  EXPECT_FALSE(ReadAll(out + "/wls_esf.pos").empty());
  // Same scenario again: the log is reused.
  ASSERT_EQ(std::system(cmd.c_str()), 0) << ReadAll(out + ".stdout");
  EXPECT_NE(ReadAll(out + ".stdout").find("reusing the log"), std::string::npos);
}

TEST(Experiment, MonteCarloSubsetOfSeeds) {
  const std::string out = ::testing::TempDir() + "/experiment_montecarlo";
  const std::string cmd = std::string(SKYGRAPH_BINARY_DIR) + "/apps/skygraph_experiment --flagfile=" +
                          SKYGRAPH_SOURCE_DIR + "/config/experiments/perception_montecarlo.flags --scenario=" +
                          SKYGRAPH_SOURCE_DIR + "/config/scenarios/random_street.flags --seeds=4-5" +
                          " --set=\"duration_s=4|lidar_azimuth_step_deg=1\" --out=" + out + " > " + out + ".stdout 2>&1";
  ASSERT_EQ(std::system(("rm -rf " + out).c_str()), 0);
  ASSERT_EQ(std::system(cmd.c_str()), 0) << ReadAll(out + ".stdout");
  const std::string stdout_text = ReadAll(out + ".stdout");
  EXPECT_NE(stdout_text.find("seed 4 (random_street_4"), std::string::npos) << stdout_text;
  EXPECT_NE(stdout_text.find("seed 5 (random_street_5"), std::string::npos) << stdout_text;
  EXPECT_NE(stdout_text.find("Monte-Carlo over 2 scenes"), std::string::npos) << stdout_text;
  EXPECT_NE(ReadAll(out + "/table.txt").find("recall [95% Wilson]"), std::string::npos);
  const auto summary = nlohmann::json::parse(ReadAll(out + "/summary.json"));
  EXPECT_EQ(summary.at("scenes").get<int>(), 2);
  EXPECT_GE(summary.at("nlos").at("precision").get<double>(), 0.0);
  EXPECT_LE(summary.at("nlos").at("recall").get<double>(), 1.0);
  EXPECT_NE(ReadAll(out + "/montecarlo.csv").find("\n5,random_street_5,"), std::string::npos);
  // A bad range is refused with the flag's text.
  const std::string bad = std::string(SKYGRAPH_BINARY_DIR) + "/apps/skygraph_experiment --scenario=" +
                          SKYGRAPH_SOURCE_DIR + "/config/scenarios/random_street.flags --seeds=9-3 --out=" + out +
                          " > " + out + ".bad 2>&1";
  EXPECT_NE(std::system(bad.c_str()), 0);
  EXPECT_NE(ReadAll(out + ".bad").find("--seeds=9-3: expected a seed range"), std::string::npos) << ReadAll(out + ".bad");
}

TEST(Experiment, BadScenarioOverrideFails) {
  const std::string out = ::testing::TempDir() + "/experiment_bad";
  const std::string cmd = std::string(SKYGRAPH_BINARY_DIR) + "/apps/skygraph_experiment --scenario=" +
                          SKYGRAPH_SOURCE_DIR + "/config/scenarios/busstop_static.flags --set=\"lidar_height_m=-2\" --out=" +
                          out + " > " + out + ".stdout 2>&1";
  EXPECT_NE(std::system(cmd.c_str()), 0);
  EXPECT_NE(ReadAll(out + ".stdout").find("--lidar_height_m=-2: must be a height above the ground"), std::string::npos)
      << ReadAll(out + ".stdout");
}

}  // namespace
