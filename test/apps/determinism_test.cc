// Determinism (issue 13): two runs of the same job give byte-identical
// outputs. skygraph_solve on a short real log (UrbanNav TST, every mode
// family) and on a short simulated log with LiDAR NLOS marks, and
// skygraph_simulate itself, are each run twice into the same output path;
// every file of the two runs is compared byte by byte. summary.json carries
// wall-clock timings by definition ("solver_time_s" per mode, the "time_s"
// object): it is compared as JSON with exactly those keys removed, every
// other value byte-identical as written.
//
// Threads: the Ceres solvers run with num_threads = 1 (factors/graph_solver.cc,
// solver and covariance options) and nothing else in Skygraph starts a
// thread, so there is no 1-vs-2-thread case to compare (docs/robustness.md).
#include <sys/stat.h>

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "test/support/test_data.h"

namespace {

namespace fs = std::filesystem;

const std::string kBin = std::string(SKYGRAPH_BINARY_DIR) + "/apps/";
const std::set<std::string> kTimingKeys = {"solver_time_s", "time_s"};

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A small JSON reader that writes the value back canonically (no
// whitespace) without the keys in `drop`; numbers, strings and literals keep
// their text. Returns false on malformed JSON.
class JsonCanon {
 public:
  JsonCanon(std::string text, const std::set<std::string>& drop) : s_(std::move(text)), drop_(drop) {}
  bool Run(std::string* out) {
    if (!Value(out)) return false;
    Space();
    return i_ == s_.size();
  }

 private:
  void Space() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  bool String(std::string* out) {
    if (i_ >= s_.size() || s_[i_] != '"') return false;
    const size_t start = i_++;
    while (i_ < s_.size() && s_[i_] != '"') i_ += s_[i_] == '\\' ? 2 : 1;
    if (i_ >= s_.size()) return false;
    ++i_;
    out->append(s_, start, i_ - start);
    return true;
  }
  bool Value(std::string* out) {
    Space();
    if (i_ >= s_.size()) return false;
    const char c = s_[i_];
    if (c == '"') return String(out);
    if (c == '{' || c == '[') {
      const bool object = c == '{';
      const char close = object ? '}' : ']';
      ++i_;
      out->push_back(c);
      bool first = true;
      Space();
      if (i_ < s_.size() && s_[i_] == close) {
        out->push_back(close);
        ++i_;
        return true;
      }
      while (true) {
        std::string key, value;
        if (object) {
          Space();
          if (!String(&key)) return false;
          Space();
          if (i_ >= s_.size() || s_[i_++] != ':') return false;
        }
        if (!Value(&value)) return false;
        if (!object || drop_.count(key.substr(1, key.size() - 2)) == 0) {
          if (!first) out->push_back(',');
          first = false;
          if (object) *out += key + ":";
          *out += value;
        }
        Space();
        if (i_ >= s_.size()) return false;
        if (s_[i_] == ',') {
          ++i_;
          continue;
        }
        if (s_[i_] != close) return false;
        ++i_;
        out->push_back(close);
        return true;
      }
    }
    const size_t start = i_;
    while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '-' || s_[i_] == '+' ||
                              s_[i_] == '.')) {
      ++i_;
    }
    if (i_ == start) return false;
    out->append(s_, start, i_ - start);
    return true;
  }
  const std::string s_;
  const std::set<std::string>& drop_;
  size_t i_ = 0;
};

std::string CanonicalSummary(const std::string& path) {
  std::string out;
  JsonCanon canon(ReadAll(path), kTimingKeys);
  EXPECT_TRUE(canon.Run(&out)) << path << ": not valid JSON";
  return out;
}

// Relative path -> size of every regular file under dir.
std::map<std::string, uintmax_t> ListFiles(const std::string& dir) {
  std::map<std::string, uintmax_t> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = e.file_size();
  }
  return files;
}

// Compares every file of two output trees; returns the number compared.
int ExpectSameOutputs(const std::string& a, const std::string& b) {
  const auto files_a = ListFiles(a), files_b = ListFiles(b);
  std::set<std::string> names_a, names_b;
  for (const auto& [name, size] : files_a) names_a.insert(name);
  for (const auto& [name, size] : files_b) names_b.insert(name);
  EXPECT_EQ(names_a, names_b) << a << " and " << b << " hold different files";
  int compared = 0;
  for (const std::string& name : names_a) {
    if (names_b.count(name) == 0) continue;
    ++compared;
    if (fs::path(name).filename() == "summary.json") {
      const std::string ca = CanonicalSummary(a + "/" + name), cb = CanonicalSummary(b + "/" + name);
      EXPECT_FALSE(ca.empty());
      EXPECT_EQ(ca, cb) << name << " differs beyond its timing keys";
      EXPECT_EQ(ca.find("\"time_s\""), std::string::npos) << "timing keys were not removed";
    } else {
      EXPECT_TRUE(ReadAll(a + "/" + name) == ReadAll(b + "/" + name)) << name << " differs between the two runs";
    }
  }
  return compared;
}

// Runs command twice with its output in out; the first run's tree is moved
// to out + ".run1" so both runs write to the same path (paths appear in the
// .pos headers and the flag files). Returns the first run's directory.
std::string RunTwice(const std::string& command, const std::string& out) {
  const std::string first = out + ".run1";
  fs::remove_all(out);
  fs::remove_all(first);
  EXPECT_EQ(std::system((command + " > " + out + ".stdout 2>&1").c_str()), 0) << ReadAll(out + ".stdout");
  fs::rename(out, first);
  EXPECT_EQ(std::system((command + " > " + out + ".stdout 2>&1").c_str()), 0) << ReadAll(out + ".stdout");
  return first;
}

TEST(Determinism, SolveRealLogTwiceIsByteIdentical) {
  const std::string dir = "gnss/hk_tst_ublox_m8t_20190428/";
  SKYGRAPH_REQUIRE_DATA(dir + "COM3_190428_124409.obs");
  const std::string d = skygraph::testing::SharedData(dir);
  const std::string out = ::testing::TempDir() + "/determinism_real";
  // The last 150 epochs: inside the ground truth (TOW 46701-47185).
  const std::string cmd = kBin + "skygraph_solve --obs=" + d + "COM3_190428_124409.obs --nav=" + d + "hksc1180.19n," +
                          d + "hksc1180.19b --truth=" + d + "groundTruth_TST.csv" +
                          " --modes=ls,ls_esf,wls_esf,wls_esf_ne,fgo,window --exclude_sats=G23,C07 --sat_csv" +
                          " --max_epochs=150 --quiet --out=" + out;
  const std::string first = RunTwice(cmd, out);
  EXPECT_GE(ExpectSameOutputs(first, out), 14);  // 6 x (.pos, .csv, _sats.csv) + summary.json + flags
  EXPECT_GT(ListFiles(out).at("fgo.pos"), 1000u);
}

TEST(Determinism, SimulateAndSolveSimulatedLogTwiceAreByteIdentical) {
  const std::string log = ::testing::TempDir() + "/determinism_sim_log";
  const std::string simulate = kBin + "skygraph_simulate --scenario=" + std::string(SKYGRAPH_SOURCE_DIR) +
                               "/config/scenarios/busstop_static.flags --set=\"duration_s=20|lidar_azimuth_step_deg=1\"" +
                               " --out=" + log;
  const std::string log_first = RunTwice(simulate, log);
  EXPECT_GE(ExpectSameOutputs(log_first, log), 8);  // obs, nav, scans, index, blocked, truth, rig, scenario

  const std::string out = ::testing::TempDir() + "/determinism_sim_solve";
  const std::string solve = kBin + "skygraph_solve --log=" + log +
                            " --modes=wls_esf,wls_esf_ne,window_ne,fgo_ne --nlos_method=geometric --sat_csv --quiet --out=" +
                            out;
  const std::string first = RunTwice(solve, out);
  EXPECT_GE(ExpectSameOutputs(first, out), 10);
  EXPECT_TRUE(ListFiles(out).count("nlos.csv"));
  EXPECT_NE(ReadAll(out + "/summary.json").find("\"nlos\""), std::string::npos);
}

TEST(Determinism, SummaryCanonicalFormDropsOnlyTimingKeys) {
  const std::string path = ::testing::TempDir() + "/determinism_canon.json";
  std::ofstream(path) << "{\n  \"modes\": {\"ls\": {\"epochs\": 3, \"solver_time_s\": 0.1}},\n"
                         "  \"input\": {\"epochs\": 3},\n  \"time_s\": {\"read_nav\": 0.1, \"total\": 0.2}\n}\n";
  EXPECT_EQ(CanonicalSummary(path), "{\"modes\":{\"ls\":{\"epochs\":3}},\"input\":{\"epochs\":3}}");
}

}  // namespace
