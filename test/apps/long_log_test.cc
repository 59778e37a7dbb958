// A long log gives each epoch what a short one does (issue 12, the day-long
// log on a shorter analogue): skygraph_simulate writes a 10-minute and a
// 30-minute log of the same scene (no LiDAR), the short one's files a prefix
// of the long one's; skygraph_solve's window mode (and the snapshot
// wls_esf beside it) over each gives byte-identical rows for the 600 epochs
// they share, in window.csv / wls_esf.csv and the .pos files, while the
// truth and blocked.csv of the long log are streamed (Truth::StreamCsv,
// LosMarkStream).
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

const std::string kBin = std::string(SKYGRAPH_BINARY_DIR) + "/apps/";
const std::string kSource = SKYGRAPH_SOURCE_DIR;

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The data rows of an output (the .pos header lines, '%', and a CSV header name the inputs: not compared).
std::vector<std::string> DataRows(const std::string& path) {
  std::vector<std::string> rows;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '%' || line.rfind("gps_week", 0) == 0) continue;
    rows.push_back(line);
  }
  return rows;
}

int Run(const std::string& cmd) {
  const int raw = std::system(("cd " + kSource + " && " + cmd).c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

std::string Simulate(int duration_s) {
  const std::string dir = ::testing::TempDir() + "/long_log_test_" + std::to_string(duration_s);
  EXPECT_EQ(Run("rm -rf " + dir), 0);
  EXPECT_EQ(Run(kBin + "skygraph_simulate --scenario=config/scenarios/busstop_static.flags --set=\"duration_s=" +
                std::to_string(duration_s) + "|lidar=false\" --out=" + dir + " > " + dir + ".sim.txt 2>&1"),
            0)
      << ReadAll(dir + ".sim.txt");
  return dir;
}

std::string Solve(const std::string& log) {
  const std::string out = log + "_out";
  EXPECT_EQ(Run(kBin + "skygraph_solve --log=" + log + " --modes=wls_esf,window --quiet --out=" + out + " 2> " + out +
                ".err"),
            0)
      << ReadAll(out + ".err");
  return out;
}

TEST(LongLog, EveryEpochAsInTheShorterLog) {
  const std::string short_log = Simulate(600), long_log = Simulate(1800);
  // The analogue holds: the short log's observations and truth are where the long one's begin.
  for (const std::string f : {"/gnss/obs.rnx", "/truth.csv", "/blocked.csv"}) {
    const std::string a = ReadAll(short_log + f), b = ReadAll(long_log + f);
    ASSERT_GT(a.size(), 1000u) << f;
    ASSERT_GT(b.size(), a.size() * 2) << f;
    EXPECT_EQ(b.compare(0, a.size(), a), 0) << f << " of the 10-minute log is not a prefix of the 30-minute one";
  }
  const std::string short_out = Solve(short_log), long_out = Solve(long_log);
  for (const std::string f : {"/window.csv", "/window.pos", "/wls_esf.csv", "/wls_esf.pos"}) {
    const std::vector<std::string> a = DataRows(short_out + f), b = DataRows(long_out + f);
    ASSERT_EQ(a.size(), 600u) << f;
    ASSERT_EQ(b.size(), 1800u) << f;
    for (size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << f << " epoch " << i;
  }
  // The long run scored every epoch against the streamed truth and blocked.csv.
  const auto summary = nlohmann::json::parse(ReadAll(long_out + "/summary.json"));
  EXPECT_EQ(summary["modes"]["window"]["truth_solved"].get<int>(), 1800) << summary.dump();
  EXPECT_GT(summary["nlos"]["blocked"].get<int>(), 1000) << summary.dump();
}

}  // namespace
