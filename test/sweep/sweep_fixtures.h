// Named fixtures of the sweep tests: the programs as built (SKYGRAPH_BINARY_DIR),
// two short simulated logs without LiDAR (open_sky and busstop_static, 20 s),
// a log that cannot be solved (its navigation file removed), and CSV reading.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace skygraph::testing {

inline const std::string& BinDir() {
  static const std::string dir = std::string(SKYGRAPH_BINARY_DIR) + "/apps";
  return dir;
}

inline std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Exec {
  int status = -1;  // exit status (-1: not exited)
  std::string out, err;
};

// This process's folder under the test program's temporary folder
// (TEST_TMPDIR), without a trailing '/': ctest runs every test of a program
// as its own process, at the same time as the others, so each has its own
// logs, sweeps and command outputs.
inline std::string Tmp() {
  static const std::string dir = [] {
    std::string d = ::testing::TempDir();
    while (d.size() > 1 && d.back() == '/') d.pop_back();
    d += "/process_" + std::to_string(getpid());
    EXPECT_EQ(std::system(("mkdir -p '" + d + "'").c_str()), 0);
    return d;
  }();
  return dir;
}

// Runs a shell command line in the source tree (where config/ paths hold).
inline Exec Shell(const std::string& command) {
  static int calls = 0;
  const std::string base = Tmp() + "/shell_" + std::to_string(++calls);
  const std::string cmd = "cd " + std::string(SKYGRAPH_SOURCE_DIR) + " && " + command + " > " + base + ".out 2> " +
                          base + ".err";
  const int raw = std::system(cmd.c_str());
  Exec e;
  e.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  e.out = ReadText(base + ".out");
  e.err = ReadText(base + ".err");
  return e;
}

inline Exec Sweep(const std::string& args) { return Shell(BinDir() + "/skygraph_sweep " + args); }

// A fresh directory under the test's temporary folder.
inline std::string FreshDir(const std::string& name) {
  const std::string dir = Tmp() + "/" + name;
  EXPECT_EQ(std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str()), 0);
  return dir;
}

// A simulated log of scenario (config/scenarios/<scenario>.flags), 20 s,
// without LiDAR; made once per test program.
inline std::string ShortLog(const std::string& scenario) {
  static std::map<std::string, std::string> made;
  auto it = made.find(scenario);
  if (it != made.end()) return it->second;
  const std::string dir = Tmp() + "/logs/" + scenario;
  EXPECT_EQ(std::system(("rm -rf '" + dir + "'").c_str()), 0);
  const Exec e = Shell(BinDir() + "/skygraph_simulate --scenario=config/scenarios/" + scenario +
                       ".flags --set='duration_s=20|lidar=false' --out=" + dir);
  EXPECT_EQ(e.status, 0) << e.err;
  made[scenario] = dir;
  return dir;
}

// busstop_static without its navigation file: skygraph_solve exits 1 on it.
inline std::string BrokenLog() {
  const std::string dir = Tmp() + "/logs/broken";
  EXPECT_EQ(std::system(("rm -rf '" + dir + "' && cp -r '" + ShortLog("busstop_static") + "' '" + dir +
                         "' && rm '" + dir + "/gnss/nav.rnx'")
                            .c_str()),
            0);
  return dir;
}

// A CSV file as rows of fields (RFC 4180 quotes), the header first.
inline std::vector<std::vector<std::string>> ReadCsv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  const std::string text = ReadText(path);
  std::vector<std::string> row;
  std::string field;
  bool quoted = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') field += '"', ++i;
      else if (c == '"') quoted = false;
      else field += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      row.push_back(field), field.clear();
    } else if (c == '\n') {
      row.push_back(field), field.clear();
      rows.push_back(row), row.clear();
    } else {
      field += c;
    }
  }
  return rows;
}

// The rows of a CSV as maps column -> value.
inline std::vector<std::map<std::string, std::string>> ReadCsvRecords(const std::string& path) {
  const auto rows = ReadCsv(path);
  std::vector<std::map<std::string, std::string>> out;
  for (size_t r = 1; r < rows.size(); ++r) {
    std::map<std::string, std::string> m;
    for (size_t c = 0; c < rows[0].size() && c < rows[r].size(); ++c) m[rows[0][c]] = rows[r][c];
    out.push_back(m);
  }
  return out;
}

}  // namespace skygraph::testing
