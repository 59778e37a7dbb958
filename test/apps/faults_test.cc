// The catalogue of faults (issue 13, docs/robustness.md "A catalogue of
// faults"): one test per fault. Each simulates a small log (skygraph_simulate's
// 8 s bus-stop log: RINEX 3.04 observations and navigation, PCD scans,
// lidar/index.csv, pose.csv, rig.flags, truth.csv, blocked.csv), breaks one
// thing in it, runs the skygraph_solve program on it (a child process, so
// its exit status and peak memory are its own) and checks the three
// promises: the run goes on (or stops) with a message naming the file and
// line, the fault's count is in summary.json, and no output holds a NaN.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;

const std::string kBin = std::string(SKYGRAPH_BINARY_DIR) + "/apps/";
constexpr int kEpochs = 8;  // of the base log, 1 Hz

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::vector<std::string> ReadLines(const std::string& path) {
  std::vector<std::string> lines;
  std::ifstream in(path);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

void WriteLines(const std::string& path, const std::vector<std::string>& lines) {
  std::ofstream out(path, std::ios::trunc);
  for (const std::string& l : lines) out << l << "\n";
}

struct Child {
  int status = -1;      // exit status, -1 when it did not exit normally
  std::string stderr_text;
  long max_rss_kb = 0;  // peak resident memory of the child
};

// Runs argv[0] with argv (no shell), stdout to /dev/null, stderr captured.
Child RunChild(const std::vector<std::string>& argv, const std::string& stderr_path) {
  Child c;
  const pid_t pid = fork();
  if (pid == 0) {
    const int out = open("/dev/null", O_WRONLY);
    const int err = open(stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(out, 1);
    dup2(err, 2);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  int status = 0;
  rusage usage{};
  if (pid > 0 && wait4(pid, &status, 0, &usage) == pid) {
    c.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    c.max_rss_kb = usage.ru_maxrss;
  }
  c.stderr_text = ReadAll(stderr_path);
  return c;
}

// A number that is not one, as any writer would spell it: nan, -nan, inf,
// -inf, infinity, NaN (C printf, iostreams, Python). JSON has no NaN:
// nlohmann writes it as null, so summary.json must hold no null either.
void ExpectNoNan(const std::string& out_dir) {
  const std::regex bad("(^|[^A-Za-z_])[-+]?(nan|inf|infinity)([^A-Za-z_]|$)", std::regex::icase);
  int files = 0;
  for (const auto& e : fs::recursive_directory_iterator(out_dir)) {
    if (!e.is_regular_file()) continue;
    ++files;
    std::ifstream in(e.path());
    int line_no = 0;
    for (std::string line; std::getline(in, line);) {
      ++line_no;
      EXPECT_FALSE(std::regex_search(line, bad)) << e.path().string() << ":" << line_no << ": " << line.substr(0, 200);
      if (e.path().filename() == "summary.json") {
        EXPECT_EQ(line.find("null"), std::string::npos) << e.path().string() << ":" << line_no << ": " << line;
      }
    }
  }
  EXPECT_GT(files, 0) << out_dir << ": no output";
}

class Faults : public ::testing::Test {
 protected:
  // The base log, simulated for each test into a folder named after it
  // (ctest runs the tests as separate processes, two at a time).
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    name_ = std::string(info->test_suite_name()) + "." + info->name();
    log_ = ::testing::TempDir() + "/faults_" + name_;
    out_ = log_ + ".out";
    fs::remove_all(log_);
    fs::remove_all(out_);
    const Child sim = RunChild({kBin + "skygraph_simulate",
                                "--scenario=" + std::string(SKYGRAPH_SOURCE_DIR) + "/config/scenarios/busstop_static.flags",
                                "--set=duration_s=" + std::to_string(kEpochs) + "|lidar_azimuth_step_deg=1",
                                "--out=" + log_},
                               log_ + ".simulate.stderr");
    ASSERT_EQ(sim.status, 0) << sim.stderr_text;
    obs_ = log_ + "/gnss/obs.rnx";
    lines_ = ReadLines(obs_);
    for (size_t i = 0; i < lines_.size(); ++i) {
      if (!lines_[i].empty() && lines_[i][0] == '>') epochs_.push_back(i);
    }
    ASSERT_EQ(epochs_.size(), static_cast<size_t>(kEpochs));
  }

  // skygraph_solve on the log with a snapshot, an NLOS-excluding snapshot,
  // the window and the batch solver, LiDAR marks and every output format.
  Child Solve(const std::vector<std::string>& extra = {}) {
    std::vector<std::string> argv = {kBin + "skygraph_solve", "--log=" + log_,
                                     "--modes=ls,wls_esf,wls_esf_ne,window_ne,fgo", "--nlos_method=geometric",
                                     "--sat_csv", "--quiet", "--out=" + out_};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return RunChild(argv, log_ + ".stderr");
  }

  nlohmann::json Summary() const {
    const std::string text = ReadAll(out_ + "/summary.json");
    EXPECT_FALSE(text.empty()) << out_ << "/summary.json missing";
    return text.empty() ? nlohmann::json() : nlohmann::json::parse(text);
  }

  // Observation file line (1-based) of the satellite records of epoch k.
  int EpochLine(int k) const { return static_cast<int>(epochs_[k]) + 1; }
  void WriteObs() const { WriteLines(obs_, lines_); }
  // Replaces columns [begin, end) (0-based) of a line with text, right-aligned.
  void SetField(size_t line, size_t begin, size_t end, const std::string& text) {
    std::string& l = lines_[line];
    l.replace(begin, end - begin, std::string(end - begin - text.size(), ' ') + text);
  }
  int NumSats(int k) const { return std::stoi(lines_[epochs_[k]].substr(32, 3)); }
  void SetNumSats(int k, int n) { SetField(epochs_[k], 32, 35, std::to_string(n)); }

  // The run went on: every mode reported the epochs it was given.
  void ExpectWentOn(const Child& run, const nlohmann::json& j, int mode_epochs) {
    EXPECT_EQ(run.status, 0) << run.stderr_text;
    EXPECT_EQ(j["status"], "ok");
    for (const auto& [mode, m] : j["modes"].items()) EXPECT_EQ(m["epochs"].get<int>(), mode_epochs) << mode;
  }

  std::string name_, log_, out_, obs_;
  std::vector<std::string> lines_;  // of obs.rnx
  std::vector<size_t> epochs_;      // index in lines_ of every epoch record
};

TEST_F(Faults, EpochTruncatedMidRecord) {
  // The file ends in the fifth satellite record of the last epoch, mid-line.
  const size_t cut = epochs_[kEpochs - 1] + 5;
  lines_.resize(cut + 1);
  lines_[cut] = lines_[cut].substr(0, 30);
  WriteObs();
  const Child run = Solve();
  const auto j = Summary();
  ExpectWentOn(run, j, kEpochs - 1);
  EXPECT_NE(run.stderr_text.find(obs_ + ":" + std::to_string(EpochLine(kEpochs - 1)) +
                                 ": epoch announces 14 satellites, found 5 before the end of the file"),
            std::string::npos)
      << run.stderr_text;
  EXPECT_EQ(j["input"]["epochs_skipped"], 1);
  EXPECT_EQ(j["input"]["epochs"], kEpochs - 1);
  ExpectNoNan(out_);
}

TEST_F(Faults, EpochAnnouncesMoreSatellitesThanFollow) {
  const int n = NumSats(2);
  SetNumSats(2, n + 2);
  WriteObs();
  const Child run = Solve();
  const auto j = Summary();
  ExpectWentOn(run, j, kEpochs - 1);
  EXPECT_NE(run.stderr_text.find(obs_ + ":" + std::to_string(EpochLine(2)) + ": epoch announces " +
                                 std::to_string(n + 2) + " satellites, found " + std::to_string(n)),
            std::string::npos)
      << run.stderr_text;
  EXPECT_EQ(j["input"]["epochs_skipped"], 1);
  ExpectNoNan(out_);
}

TEST_F(Faults, EpochAnnouncesFewerSatellitesThanFollow) {
  const int n = NumSats(2);
  SetNumSats(2, n - 2);
  WriteObs();
  const Child run = Solve();
  const auto j = Summary();
  ExpectWentOn(run, j, kEpochs - 1);
  EXPECT_NE(run.stderr_text.find(obs_ + ":" + std::to_string(EpochLine(2)) + ": epoch announces " +
                                 std::to_string(n - 2) + " satellites, found more satellite records"),
            std::string::npos)
      << run.stderr_text;
  EXPECT_EQ(j["input"]["epochs_skipped"], 1);
  ExpectNoNan(out_);
}

TEST_F(Faults, DuplicatedEpochIsSkipped) {
  // Epoch 3 written twice.
  std::vector<std::string> copy(lines_.begin() + epochs_[3], lines_.begin() + epochs_[4]);
  const int dup_line = static_cast<int>(epochs_[4]) + 1;
  lines_.insert(lines_.begin() + epochs_[4], copy.begin(), copy.end());
  WriteObs();
  const Child run = Solve();
  const auto j = Summary();
  ExpectWentOn(run, j, kEpochs);
  EXPECT_NE(run.stderr_text.find(obs_ + ":" + std::to_string(dup_line) + ": epoch 2018-05-21 07:00:03.000 GPST repeats"),
            std::string::npos)
      << run.stderr_text;
  EXPECT_EQ(j["faults"]["epochs_out_of_order"], 1);
  EXPECT_EQ(j["input"]["epochs"], kEpochs + 1);
  ExpectNoNan(out_);
}

TEST_F(Faults, BackwardsEpochIsSkipped) {
  // Epochs 4 and 5 swapped: 5 is read first, then 4 goes back in time.
  std::vector<std::string> e4(lines_.begin() + epochs_[4], lines_.begin() + epochs_[5]);
  std::vector<std::string> e5(lines_.begin() + epochs_[5], lines_.begin() + epochs_[6]);
  std::vector<std::string> swapped(lines_.begin(), lines_.begin() + epochs_[4]);
  swapped.insert(swapped.end(), e5.begin(), e5.end());
  const int back_line = static_cast<int>(swapped.size()) + 1;
  swapped.insert(swapped.end(), e4.begin(), e4.end());
  swapped.insert(swapped.end(), lines_.begin() + epochs_[6], lines_.end());
  lines_ = swapped;
  WriteObs();
  const Child run = Solve();
  const auto j = Summary();
  ExpectWentOn(run, j, kEpochs - 1);
  EXPECT_NE(run.stderr_text.find(obs_ + ":" + std::to_string(back_line) +
                                 ": epoch 2018-05-21 07:00:04.000 GPST is before the previous epoch"),
            std::string::npos)
      << run.stderr_text;
  EXPECT_EQ(j["faults"]["epochs_out_of_order"], 1);
  ExpectNoNan(out_);
}

TEST_F(Faults, ReceiverClockJumpIsCountedAndSolvedThrough) {
  // From epoch 4 on every pseudorange is 1 ms (c * 1e-3 m) longer, the
  // carrier phase unchanged: a receiver that steers its clock in
  // millisecond steps.
  for (size_t i = epochs_[4]; i < lines_.size(); ++i) {
    if (lines_[i].empty() || lines_[i][0] == '>') continue;
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%14.3f", std::stod(lines_[i].substr(3, 14)) + 299792.458);
    SetField(i, 3, 17, buf);
  }
  WriteObs();
  const Child run = Solve();
  const auto j = Summary();
  ExpectWentOn(run, j, kEpochs);
  EXPECT_NE(run.stderr_text.find(obs_ + ":" + std::to_string(EpochLine(4)) + ": receiver clock jump of +1.000 ms"),
            std::string::npos)
      << run.stderr_text;
  EXPECT_EQ(j["faults"]["receiver_clock_jumps"], 1);
  for (const auto& [mode, m] : j["modes"].items()) {
    EXPECT_EQ(m["solved"], kEpochs) << mode;
    EXPECT_LT(m["error_3d_m"]["max"].get<double>(), 30.0) << mode;  // the jump goes into the clock, not the position
  }
  ExpectNoNan(out_);
}

// Navigation file records: 8 lines each after the header (RINEX 3 GPS/BDS).
class NavFaults : public Faults {
 protected:
  void SetUp() override {
    Faults::SetUp();
    nav_path_ = log_ + "/gnss/nav.rnx";
    nav_ = ReadLines(nav_path_);
  }
  // Applies f to every record of G07; f returns false to delete the record.
  template <typename F>
  void EditG07(F f) {
    std::vector<std::string> out;
    size_t i = 0;
    for (; i < nav_.size() && nav_[i].find("END OF HEADER") == std::string::npos; ++i) out.push_back(nav_[i]);
    out.push_back(nav_[i++]);
    while (i < nav_.size()) {
      std::vector<std::string> rec(nav_.begin() + i, nav_.begin() + std::min(nav_.size(), i + 8));
      i += 8;
      if (rec[0].rfind("G07", 0) == 0 && !f(&rec)) continue;
      out.insert(out.end(), rec.begin(), rec.end());
    }
    WriteLines(nav_path_, out);
  }
  void ExpectG07Rejected(const std::string& reason, const std::string& key) {
    const Child run = Solve();
    const auto j = Summary();
    ExpectWentOn(run, j, kEpochs);
    EXPECT_NE(run.stderr_text.find(obs_ + ":" + std::to_string(EpochLine(0)) + ": G07: " + reason), std::string::npos)
        << run.stderr_text;
    EXPECT_EQ(j["faults"][key], kEpochs);  // G07 at every epoch
    const std::string sats = ReadAll(out_ + "/wls_esf_sats.csv");
    EXPECT_NE(sats.find(",G07,0," + reason + ","), std::string::npos);
    for (const auto& [mode, m] : j["modes"].items()) EXPECT_EQ(m["solved"], kEpochs) << mode;
    ExpectNoNan(out_);
  }
  std::string nav_path_;
  std::vector<std::string> nav_;
};

TEST_F(NavFaults, SatelliteWithoutEphemeris) {
  EditG07([](std::vector<std::string>*) { return false; });
  ExpectG07Rejected("no_ephemeris", "satellites_no_ephemeris");
}

TEST_F(NavFaults, SatelliteWithUnhealthyEphemeris) {
  EditG07([](std::vector<std::string>* r) {
    (*r)[6].replace(23, 19, " 1.000000000000E+00");  // SV health (broadcast orbit 6, field 2)
    return true;
  });
  ExpectG07Rejected("unhealthy", "satellites_unhealthy");
}

TEST_F(NavFaults, SatelliteWithEphemerisFarOutsideItsFitInterval) {
  // Only one G07 record, moved 15 h before the log (toc, toe, transmission time).
  EditG07([](std::vector<std::string>* r) {
    if ((*r)[0].find(" 04 00 00") == std::string::npos) return false;
    (*r)[0].replace(4, 13, "2018 05 20 16");
    (*r)[3].replace(4, 19, " 5.760000000000E+04");
    (*r)[7].replace(4, 19, " 5.757000000000E+04");
    return true;
  });
  ExpectG07Rejected("ephemeris_too_old", "satellites_ephemeris_too_old");
}

TEST_F(Faults, ZeroToFourUsableSatellites) {
  // Epochs 0-4 keep 0, 1, 2, 3 and 4 of their GPS satellites.
  std::vector<std::string> out(lines_.begin(), lines_.begin() + epochs_[0]);
  for (int k = 0; k < kEpochs; ++k) {
    const size_t end = k + 1 < kEpochs ? epochs_[k + 1] : lines_.size();
    std::vector<std::string> sats(lines_.begin() + epochs_[k] + 1, lines_.begin() + end);
    if (k <= 4) sats.resize(k);
    std::string header = lines_[epochs_[k]];
    header.replace(32, 3, std::string(3 - std::to_string(sats.size()).size(), ' ') + std::to_string(sats.size()));
    out.push_back(header);
    out.insert(out.end(), sats.begin(), sats.end());
  }
  lines_ = out;
  WriteObs();
  const Child run = Solve();
  const auto j = Summary();
  ExpectWentOn(run, j, kEpochs);
  EXPECT_EQ(j["faults"]["epochs_below_4_satellites"], 4);
  for (const auto& [mode, m] : j["modes"].items()) {
    EXPECT_LE(m["solved"].get<int>(), kEpochs - 4) << mode;  // nothing from 0-3 satellites
    EXPECT_GE(m["solved"].get<int>(), kEpochs - 5) << mode;  // the intact epochs
  }
  // Every epoch has its row: the unsolved ones say so, without numbers.
  const auto csv = ReadLines(out_ + "/wls_esf.csv");
  ASSERT_EQ(csv.size(), static_cast<size_t>(kEpochs + 1));
  EXPECT_NE(csv[1].find(",0,"), std::string::npos) << csv[1];
  ExpectNoNan(out_);
}

TEST_F(Faults, EverySatelliteMarkedNlos) {
  std::string all;
  for (size_t i = epochs_[0] + 1; i < epochs_[1]; ++i) all += (all.empty() ? "" : ",") + lines_[i].substr(0, 3);
  // With the LiDAR marks on (the log has scans): the user's marks win over
  // the LiDAR's "los" (they did not before issue 13's catalogue).
  const Child run = Solve({"--exclude_sats=" + all, "--modes=ls,wls_esf,wls_esf_ne,window_ne,fgo_ne"});
  const auto j = Summary();
  ExpectWentOn(run, j, kEpochs);
  EXPECT_GE(j["input"]["nlos_marks_applied"].get<int>(), kEpochs * NumSats(0));
  std::string sats = ReadAll(out_ + "/wls_esf_ne_sats.csv");
  sats = sats.substr(sats.find('\n'));  // the rows
  EXPECT_GT(sats.size(), 1000u);
  EXPECT_EQ(sats.find(",los,"), std::string::npos);
  EXPECT_EQ(sats.find(",1,,"), std::string::npos);  // no satellite used
  // The modes that exclude NLOS have nothing left; the others solve.
  EXPECT_EQ(j["modes"]["wls_esf_ne"]["solved"], 0);
  EXPECT_EQ(j["modes"]["window_ne"]["solved"], 0);
  EXPECT_EQ(j["modes"]["wls_esf"]["solved"], kEpochs);
  ExpectNoNan(out_);
}

class BadValue : public Faults {
 protected:
  // Sets the field (RINEX 3: value columns 4-17, 20-33, 36-49, 52-65 of C1C L1C D1C S1C)
  // of the first satellite of epoch 2 and checks the epoch is skipped with its line.
  void Check(int field, const std::string& text) {
    const size_t line = epochs_[2] + 1;
    SetField(line, 3 + 16 * field, 17 + 16 * field, text);
    WriteObs();
    const Child run = Solve();
    const auto j = Summary();
    ExpectWentOn(run, j, kEpochs - 1);
    EXPECT_NE(run.stderr_text.find(obs_ + ":" + std::to_string(line + 1) + ": satellite " + lines_[line].substr(0, 3) +
                                   ": observation " + std::to_string(field + 1) + " is not a number"),
              std::string::npos)
        << run.stderr_text;
    EXPECT_EQ(j["input"]["epochs_skipped"], 1);
    ExpectNoNan(out_);
  }
};

TEST_F(BadValue, NanPseudorange) { Check(0, "nan"); }
TEST_F(BadValue, InfPseudorange) { Check(0, "inf"); }
TEST_F(BadValue, NanCn0) { Check(3, "NaN"); }
TEST_F(BadValue, InfCn0) { Check(3, "-inf"); }

TEST_F(Faults, MissingCn0) {
  // No S1C/S2I value from epoch 2 on (the line ends after the Doppler).
  int cut = 0;
  for (size_t i = epochs_[2]; i < lines_.size(); ++i) {
    if (lines_[i].empty() || lines_[i][0] == '>') continue;
    lines_[i].resize(std::min<size_t>(lines_[i].size(), 51));
    ++cut;
  }
  WriteObs();
  const Child run = Solve();
  const auto j = Summary();
  ExpectWentOn(run, j, kEpochs);
  EXPECT_EQ(j["faults"]["satellites_without_cn0"], cut);
  for (const auto& [mode, m] : j["modes"].items()) EXPECT_EQ(m["solved"], kEpochs) << mode;
  ExpectNoNan(out_);
}

// The scans: lidar/index.csv rows 2.. name 000000.pcd, 000010.pcd, ... (1 Hz).
TEST_F(Faults, EmptyScan) {
  std::ofstream(log_ + "/lidar/000020.pcd") << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                                                "WIDTH 0\nHEIGHT 1\nPOINTS 0\nDATA ascii\n";
  const Child run = Solve();
  const auto j = Summary();
  ExpectWentOn(run, j, kEpochs);
  EXPECT_NE(run.stderr_text.find(log_ + "/lidar/index.csv:4: " + log_ + "/lidar/000020.pcd: empty scan"),
            std::string::npos)
      << run.stderr_text;
  EXPECT_EQ(j["faults"]["lidar_scans_unreadable"], 1);
  EXPECT_EQ(j["nlos"]["lidar_epochs"], kEpochs - 1);
  ExpectNoNan(out_);
}

TEST_F(Faults, NanPointsAreDroppedAndCounted) {
  std::ofstream(log_ + "/lidar/000020.pcd") << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                                                "WIDTH 5\nHEIGHT 1\nPOINTS 5\nDATA ascii\n"
                                                "nan nan nan\n1 2 nan\ninf 0 0\n5 1 0.5\n6 1 0.5\n";
  const Child run = Solve();
  const auto j = Summary();
  ExpectWentOn(run, j, kEpochs);
  EXPECT_NE(run.stderr_text.find(log_ + "/lidar/index.csv:4: " + log_ + "/lidar/000020.pcd: 3 points"),
            std::string::npos)
      << run.stderr_text;
  EXPECT_EQ(j["faults"]["lidar_points_dropped"], 3);
  EXPECT_EQ(j["nlos"]["lidar_epochs"], kEpochs);
  ExpectNoNan(out_);
}

TEST_F(Faults, IndexRowNamingAMissingScan) {
  fs::remove(log_ + "/lidar/000030.pcd");
  const Child run = Solve();
  const auto j = Summary();
  ExpectWentOn(run, j, kEpochs);
  EXPECT_NE(run.stderr_text.find(log_ + "/lidar/index.csv:5: " + log_ + "/lidar/000030.pcd: cannot open"),
            std::string::npos)
      << run.stderr_text;
  EXPECT_EQ(j["faults"]["lidar_scans_unreadable"], 1);
  EXPECT_EQ(j["nlos"]["lidar_epochs"], kEpochs - 1);
  ExpectNoNan(out_);
}

TEST_F(Faults, ScanFarFromAnyEpoch) {
  auto index = ReadLines(log_ + "/lidar/index.csv");
  index.push_back("2002,112600.000,000070.pcd");  // 1000 s after the log
  WriteLines(log_ + "/lidar/index.csv", index);
  const Child run = Solve();
  const auto j = Summary();
  ExpectWentOn(run, j, kEpochs);
  EXPECT_EQ(j["faults"]["lidar_scans_unused"], 1);
  EXPECT_EQ(j["nlos"]["lidar_epochs"], kEpochs);
  ExpectNoNan(out_);
}

TEST_F(Faults, GapInPoseCsv) {
  // pose.csv loses the rows of 111602-111604 s (a 4 s gap, more than
  // pose_max_gap_s = 1 s) and rig.flags its static heading.
  auto pose = ReadLines(log_ + "/pose.csv");
  pose.erase(pose.begin() + 3, pose.begin() + 6);
  WriteLines(log_ + "/pose.csv", pose);
  auto rig = ReadLines(log_ + "/rig.flags");
  rig.erase(std::remove_if(rig.begin(), rig.end(), [](const std::string& l) { return l.find("static_heading") != std::string::npos; }),
            rig.end());
  WriteLines(log_ + "/rig.flags", rig);
  const Child run = Solve();
  const auto j = Summary();
  ExpectWentOn(run, j, kEpochs);
  EXPECT_NE(run.stderr_text.find(log_ + "/lidar/index.csv:5: pose.csv has no attitude within"), std::string::npos)
      << run.stderr_text;
  EXPECT_EQ(j["faults"]["lidar_epochs_without_attitude"], 1);  // 111603 s; 111602 and 111604 are 1 s from a row
  EXPECT_EQ(j["nlos"]["lidar_epochs"], kEpochs - 1);
  EXPECT_EQ(j["faults"]["lidar_scans_unused"], 0);
  ExpectNoNan(out_);
}

TEST_F(Faults, TruthThatDoesNotOverlapTheLog) {
  auto truth = ReadLines(log_ + "/truth.csv");
  for (size_t i = 1; i < truth.size(); ++i) truth[i].replace(0, 4, "2003");  // a week later
  WriteLines(log_ + "/truth.csv", truth);
  const Child run = Solve();
  const auto j = Summary();
  ExpectWentOn(run, j, kEpochs);
  EXPECT_NE(run.stderr_text.find(log_ + "/truth.csv: covers none of the 8 epochs"), std::string::npos) << run.stderr_text;
  EXPECT_EQ(j["faults"]["epochs_without_truth"], kEpochs);
  for (const auto& [mode, m] : j["modes"].items()) {
    EXPECT_EQ(m["truth_epochs"], 0) << mode;
    EXPECT_EQ(m["solved"], kEpochs) << mode;
  }
  ExpectNoNan(out_);
}

TEST_F(Faults, TenMegabyteLine) {
  // A 10 MB line of digits after the satellites of epoch 2: cut to 1 MiB by
  // the line reader; epoch 2 then has a record too many and is skipped up to
  // the next epoch record.
  const int long_line = static_cast<int>(epochs_[3]) + 1;
  lines_.insert(lines_.begin() + epochs_[3], std::string(10 << 20, '7'));
  WriteObs();
  const Child run = Solve();
  const auto j = Summary();
  ExpectWentOn(run, j, kEpochs - 1);
  EXPECT_NE(run.stderr_text.find(obs_ + ":" + std::to_string(long_line) + ": line longer than 1048576 bytes"),
            std::string::npos)
      << run.stderr_text.substr(0, 2000);
  EXPECT_NE(run.stderr_text.find(obs_ + ":" + std::to_string(EpochLine(2)) + ": epoch announces 14 satellites, found more"),
            std::string::npos)
      << run.stderr_text.substr(0, 2000);
  EXPECT_LT(run.stderr_text.size(), 20000u);  // the line is quoted, not copied
  EXPECT_EQ(j["faults"]["obs_long_lines"], 1);
  EXPECT_EQ(j["input"]["epochs_skipped"], 1);
  EXPECT_EQ(j["input"]["epochs"], kEpochs - 1);
  ExpectNoNan(out_);
}

TEST_F(Faults, TenMegabyteLineInEveryOtherFileOfTheLog) {
  // The same 10 MB line in the navigation file and in each CSV / flag file
  // of the log, one at a time (the file restored after each run). Every
  // reader reads through LineReader, which keeps 1 MiB of a line: the
  // navigation record it falls in is skipped and counted, the run goes on;
  // a CSV row or rig.flags line that does not parse stops the run with its
  // file:line, and summary.json says so. The line is never copied into a
  // message.
  struct Case {
    std::string file;     // in the log
    int line;             // 1-based line the long line is inserted as
    bool goes_on;         // the run goes on
    std::string message;  // after "file:line: "
  };
  const int nav_lines = static_cast<int>(ReadLines(log_ + "/gnss/nav.rnx").size());
  const std::vector<Case> cases = {
      {"truth.csv", 4, false, "expected gps_week,gps_tow_s,lat_deg,lon_deg,height_m"},
      {"lidar/index.csv", 4, false, "expected gps_week,gps_tow_s,file"},
      {"pose.csv", 4, false, "expected gps_week,gps_tow_s,roll_deg,pitch_deg,heading_deg"},
      {"blocked.csv", 4, false, "expected gps_week,gps_tow_s,sat[,state,reason]"},
      {"rig.flags", 4, false, "expected --name=value"},
      {"gnss/nav.rnx", nav_lines / 2 + 1, true, "expected a satellite id"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.file);
    const std::string path = log_ + "/" + c.file;
    const std::vector<std::string> original = ReadLines(path);
    ASSERT_GT(static_cast<int>(original.size()), c.line) << path;
    std::vector<std::string> broken = original;
    broken.insert(broken.begin() + (c.line - 1), std::string(10 << 20, '7'));
    WriteLines(path, broken);
    fs::remove_all(out_);
    const Child run = Solve();
    const auto j = Summary();
    EXPECT_LT(run.stderr_text.size(), 20000u);  // quoted, not copied
    if (c.goes_on) {
      ExpectWentOn(run, j, kEpochs);
      EXPECT_GE(j["input"]["nav_records_skipped"].get<int>(), 1);
      // The message names the long line (or the record it cut short, just before it).
      EXPECT_NE(run.stderr_text.find(path + ":" + std::to_string(c.line) + ": " + c.message), std::string::npos)
          << run.stderr_text;
    } else {
      const std::string message = path + ":" + std::to_string(c.line) + ": " + c.message;
      EXPECT_EQ(run.status, 1) << run.stderr_text;
      EXPECT_NE(run.stderr_text.find(message), std::string::npos) << run.stderr_text;
      EXPECT_EQ(j["status"], "failed");
      EXPECT_EQ(j["error"].get<std::string>().rfind(message, 0), 0u) << j["error"];
    }
    ExpectNoNan(out_);
    WriteLines(path, original);
  }
}

TEST_F(Faults, HeaderErrorStopsWithAFailedSummary) {
  // The observation file's first line is not the RINEX VERSION / TYPE
  // record: nothing can be read, the run stops (exit status 1) with the
  // file and line, and summary.json says it failed and why, with no mode
  // and every count 0.
  lines_[0] = "this is not a RINEX file";
  WriteObs();
  const Child run = Solve();
  EXPECT_EQ(run.status, 1) << run.stderr_text;
  const std::string message = obs_ + ":1: expected the header record 'RINEX VERSION / TYPE'";
  EXPECT_NE(run.stderr_text.find(message), std::string::npos) << run.stderr_text;
  const auto j = Summary();
  EXPECT_EQ(j["status"], "failed");
  EXPECT_EQ(j["error"].get<std::string>().rfind(message, 0), 0u) << j["error"];
  EXPECT_TRUE(j["modes"].empty());
  EXPECT_EQ(j["input"]["epochs"], 0);
  EXPECT_EQ(j["faults"]["epochs_out_of_order"], 0);
  EXPECT_EQ(j["settings"]["skygraph_solve"]["log"], log_);
  ExpectNoNan(out_);
}

TEST_F(Faults, TwoGigabyteFileOfZeros) {
  // obs.rnx replaced by 2 GiB of NUL bytes, sparse (no disk used): one
  // "line" without a newline. It is streamed in 64 KiB pieces with 1 MiB
  // kept, so the program's peak memory stays far below the file.
  fs::remove(obs_);
  {
    std::ofstream create(obs_);
  }
  ASSERT_EQ(::truncate(obs_.c_str(), 2LL << 30), 0);
  ASSERT_EQ(fs::file_size(obs_), 2ull << 30);
  const Child run = Solve();
  EXPECT_EQ(run.status, 1) << run.stderr_text;  // bad data: stops cleanly
  EXPECT_NE(run.stderr_text.find(obs_ + ":1: expected the header record 'RINEX VERSION / TYPE'"), std::string::npos)
      << run.stderr_text.substr(0, 2000);
  EXPECT_LT(run.stderr_text.size(), 2000u);
  EXPECT_EQ(run.stderr_text.find('\0'), std::string::npos);  // the quoted bytes are printable
  EXPECT_LT(run.max_rss_kb, 200 * 1024) << "peak RSS " << run.max_rss_kb << " kB";
  std::printf("skygraph_solve peak RSS: %ld kB\n", run.max_rss_kb);  // the figure of docs/robustness.md
  const auto j = Summary();  // the failure, said where a tool reading the outputs looks
  EXPECT_EQ(j["status"], "failed");
  EXPECT_EQ(j["error"].get<std::string>().rfind(obs_ + ":1: expected the header record", 0), 0u) << j["error"];
  ExpectNoNan(out_);  // skygraph_solve.flags, summary.json
  fs::remove(obs_);
}

TEST_F(Faults, ScanOfTwoGigabytesOfZeros) {
  // A scan of the index replaced by 2 GiB of NUL bytes (sparse): the PCD
  // reader refuses its first "line" after 1 MiB; the scan's epoch is not
  // marked and the run goes on.
  const std::string scan = log_ + "/lidar/000020.pcd";
  fs::remove(scan);
  { std::ofstream create(scan); }
  ASSERT_EQ(::truncate(scan.c_str(), 2LL << 30), 0);
  const Child run = Solve();
  const auto j = Summary();
  ExpectWentOn(run, j, kEpochs);
  EXPECT_NE(run.stderr_text.find(log_ + "/lidar/index.csv:4: " + scan + ":1: header line longer than 1048576 bytes"),
            std::string::npos)
      << run.stderr_text.substr(0, 2000);
  EXPECT_LT(run.max_rss_kb, 200 * 1024) << "peak RSS " << run.max_rss_kb << " kB";
  std::printf("skygraph_solve peak RSS: %ld kB\n", run.max_rss_kb);  // the figure of docs/robustness.md
  EXPECT_EQ(j["faults"]["lidar_scans_unreadable"], 1);
  EXPECT_EQ(j["nlos"]["lidar_epochs"], kEpochs - 1);
  ExpectNoNan(out_);
  fs::remove(scan);
}

}  // namespace
