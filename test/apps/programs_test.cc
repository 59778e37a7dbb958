// The four programs as a user runs them (binaries from SKYGRAPH_BINARY_DIR):
// --help grouped by module without the logging flags, exit status 0 / 1 / 2,
// the deprecated aliases, the perception flags reaching every program, the
// same flag names and defaults everywhere, and the config/ flag files equal
// to the compiled-in defaults.
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

const std::string kBin = std::string(SKYGRAPH_BINARY_DIR) + "/apps/";
const std::string kSource = SKYGRAPH_SOURCE_DIR;
const std::vector<std::string> kPrograms = {"skygraph_solve", "skygraph_detect", "skygraph_experiment",
                                            "skygraph_simulate"};

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Result {
  int status = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

std::string TestName() { return ::testing::UnitTest::GetInstance()->current_test_info()->name(); }

// Runs a program (from the source tree, where the flag files' relative paths hold).
Result Exec(const std::string& program, const std::string& args) {
  static int calls = 0;
  const std::string base = ::testing::TempDir() + "/programs_test_" + TestName() + "_" + std::to_string(++calls);
  const std::string cmd = "cd " + kSource + " && " + kBin + program + " " + args + " > " + base + ".out 2> " + base +
                          ".err";
  const int raw = std::system(cmd.c_str());
  Result r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = ReadAll(base + ".out");
  r.err = ReadAll(base + ".err");
  return r;
}

std::string Fresh(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/programs_test_" + name;
  EXPECT_EQ(std::system(("rm -rf " + dir).c_str()), 0);
  return dir;
}

// A short simulated bus-stop log (GNSS, LiDAR scans, blocked.csv), made once
// per test (ctest runs the tests in parallel processes).
const std::string& Log() {
  static const std::string log = [] {
    const std::string dir = Fresh("log_" + TestName());
    const Result r = Exec("skygraph_simulate", "--scenario=config/scenarios/busstop_static.flags "
                                            "--set=\"duration_s=20|lidar_azimuth_step_deg=1\" --out=" + dir);
    EXPECT_EQ(r.status, 0) << r.err;
    return dir;
  }();
  return log;
}

// Our flags of a program, from gflags' --helpxml: name -> (type, default, current).
struct XmlFlag {
  std::string file, meaning, type, default_value, current;
  bool alias() const { return meaning.rfind("deprecated alias of", 0) == 0; }
};
std::map<std::string, XmlFlag> Flags(const std::string& program, const std::string& args = "") {
  const Result r = Exec(program, args + " --helpxml");
  EXPECT_EQ(r.status, 0) << program << " " << args << ": " << r.err;
  std::map<std::string, XmlFlag> out;
  const std::regex flag(
      "<flag><file>([^<]*)</file><name>([^<]*)</name><meaning>([^<]*)</meaning><default>([^<]*)</default>"
      "<current>([^<]*)</current><type>([^<]*)</type>");
  for (std::sregex_iterator it(r.out.begin(), r.out.end(), flag), end; it != end; ++it) {
    const std::string file = (*it)[1];
    if (file.rfind("skygraph: ", 0) != 0) continue;  // glog's and gflags' own
    out[(*it)[2]] = XmlFlag{file, (*it)[3], (*it)[6], (*it)[4], (*it)[5]};
  }
  return out;
}

// The --name of every flag line of a flag file.
std::vector<std::string> FileFlags(const std::string& path) {
  std::vector<std::string> names;
  std::ifstream in(kSource + "/" + path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("--", 0) != 0) continue;
    names.push_back(line.substr(2, line.find('=') - 2));
  }
  return names;
}

bool IsPerception(const XmlFlag& f) {
  if (f.alias()) return false;
  return f.file.rfind("skygraph: perception", 0) == 0 || f.file.rfind("skygraph: LiDAR", 0) == 0;
}

TEST(Programs, HelpShowsUsageAndOwnFlagsFirstGroupedByModule) {
  for (const std::string& p : kPrograms) {
    const Result help = Exec(p, "--help");
    EXPECT_EQ(help.status, 0) << p;
    EXPECT_EQ(help.out.rfind(p + ": ", 0), 0u) << help.out;
    EXPECT_NE(help.out.find("usage:\n  " + p + " --"), std::string::npos) << help.out;
    EXPECT_NE(help.out.find("exit status: 0 success; 1 bad input data"), std::string::npos) << p;
    EXPECT_EQ(help.out.find("logtostderr"), std::string::npos) << p << ": glog's flags in --help";
    const size_t own = help.out.find("\n" + p + ": ");
    ASSERT_NE(own, std::string::npos) << help.out;
    const Result full = Exec(p, "--helpfull");
    EXPECT_EQ(full.status, 0) << p;
    EXPECT_NE(full.out.find("logtostderr"), std::string::npos) << p << ": --helpfull without glog's flags";
  }
  // skygraph_solve: its own group, then one per module in pipeline order.
  const std::string help = Exec("skygraph_solve", "--help").out;
  size_t last = 0;
  for (const char* title :
       {"skygraph_solve: inputs and outputs:", "solve run (", "measurement model (", "snapshot solvers and eq. (8)",
        "factor-graph modes", "LiDAR NLOS marks (", "perception: NLOS decision", "perception: crop",
        "perception: ground removal", "perception: Euclidean clustering", "perception: oriented box",
        "perception: bus classification", "perception: bus extension", "perception: detector",
        "deprecated aliases"}) {
    const size_t at = help.find(title);
    ASSERT_NE(at, std::string::npos) << title << "\n" << help;
    EXPECT_GT(at, last) << title;
    last = at;
  }
}

TEST(Programs, UsageErrorsExitTwo) {
  for (const std::string& p : kPrograms) {
    EXPECT_EQ(Exec(p, "--no_such_flag=1").status, 2) << p;
    EXPECT_EQ(Exec(p, "--out=" + Fresh("stray") + " stray_argument").status, 2) << p;
    EXPECT_EQ(Exec(p, "--flagfile=/nonexistent.flags").status, 2) << p;
  }
  const std::string out = "--out=" + Fresh("usage");
  EXPECT_EQ(Exec("skygraph_solve", "").status, 2);  // no input
  EXPECT_EQ(Exec("skygraph_detect", out).status, 2);  // no --input
  EXPECT_EQ(Exec("skygraph_experiment", "").status, 2);  // no --out
  EXPECT_EQ(Exec("skygraph_simulate", "").status, 2);  // no --out
  const Result bad_number = Exec("skygraph_solve", "--log=" + Log() + " --max_epochs=ten");
  EXPECT_EQ(bad_number.status, 2);
  EXPECT_NE(bad_number.err.find("max_epochs"), std::string::npos) << bad_number.err;
  const Result bad_segment =
      Exec("skygraph_solve", "--log=" + Log() + " " + out + " --modes=fgo --fgo_segment_epochs=20 --fgo_segment_overlap_epochs=20");
  EXPECT_EQ(bad_segment.status, 2);
  EXPECT_NE(bad_segment.err.find("fgo_segment_overlap_epochs (20) must be less than fgo_segment_epochs (20)"),
            std::string::npos)
      << bad_segment.err;
  const Result bad_choice = Exec("skygraph_detect", "--input=" + Log() + " " + out + " --weighting=huber");
  EXPECT_EQ(bad_choice.status, 2);
  EXPECT_NE(bad_choice.err.find("--weighting=huber: expected paper, rtklib or equal"), std::string::npos)
      << bad_choice.err;
  EXPECT_EQ(Exec("skygraph_experiment", out + " --log=" + Log() + " --bus_size_m=12,2").status, 2);
  EXPECT_EQ(Exec("skygraph_experiment", out + " --log=" + Log() + " --nlos_method=paper").status, 2);
  EXPECT_EQ(Exec("skygraph_simulate", out + " --set=\"lidar_height_m=-2\"").status, 2);
  EXPECT_EQ(Exec("skygraph_detect", "--input=" + Log() + " " + out + " --nlos_method=none").status, 2);
}

TEST(Programs, BadInputDataExitsOne) {
  const std::string out = Fresh("bad_data");
  Result r = Exec("skygraph_solve", "--obs=/nonexistent.obs --nav=/nonexistent.nav");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("/nonexistent.nav"), std::string::npos) << r.err;
  EXPECT_EQ(Exec("skygraph_solve", "--log=/nonexistent_log").status, 1);
  EXPECT_EQ(Exec("skygraph_solve", "--log=" + Log() + " --truth=/nonexistent_truth.csv").status, 1);
  r = Exec("skygraph_detect", "--input=/nonexistent.pcd --out=" + out);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("/nonexistent.pcd"), std::string::npos) << r.err;
  r = Exec("skygraph_simulate", "--nav=/nonexistent.nav --out=" + out + "/sim");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("/nonexistent.nav"), std::string::npos) << r.err;
  EXPECT_EQ(Exec("skygraph_experiment", "--log=/nonexistent_log --out=" + out).status, 1);
}

TEST(Programs, SolveWritesSummaryJsonWithThePerceptionSettings) {
  const std::string out = Fresh("solve");
  const Result r = Exec("skygraph_solve", "--log=" + Log() + " --out=" + out + " --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;  // --quiet
  const auto j = nlohmann::json::parse(ReadAll(out + "/summary.json"));
  for (const char* mode : {"ls", "ls_esf", "wls_esf", "wls_esf_ne"}) {
    ASSERT_TRUE(j["modes"].contains(mode)) << mode;
    EXPECT_EQ(j["modes"][mode]["epochs"].get<int>(), 20);
    EXPECT_GT(j["modes"][mode]["error_3d_m"]["rms"].get<double>(), 0.0);
  }
  EXPECT_GT(j["input"]["nlos_marks_applied"].get<int>(), 0);
  EXPECT_GT(j["nlos"]["recall"].get<double>(), 0.9);
  // Every perception flag, with its effective value, in "settings".
  const nlohmann::json& perception = j["settings"]["perception"];
  for (const std::string& name : FileFlags("config/perception.flags")) {
    EXPECT_TRUE(perception.contains(name)) << name;
  }
  EXPECT_EQ(perception["bus_length_range_m"], "10.5,14.5");
  EXPECT_EQ(perception["cluster_tolerance_m"].get<double>(), 0.5);
  EXPECT_EQ(j["settings"]["graph"]["window_epochs"].get<int>(), 10);
  // The effective flag file reruns the job.
  const std::string flags = ReadAll(out + "/skygraph_solve.flags");
  EXPECT_NE(flags.find("\n--bus_size_m=12.8,2.5,4.4\n"), std::string::npos) << flags;
  const std::string again = Fresh("solve_again");
  ASSERT_EQ(Exec("skygraph_solve", "--flagfile=" + out + "/skygraph_solve.flags --out=" + again).status, 0);
  EXPECT_EQ(ReadAll(again + "/wls_esf_ne.csv"), ReadAll(out + "/wls_esf_ne.csv"));
}

// skygraph_detect tests a possible bus's marks against the pseudorange as
// skygraph_solve does (family seed 8139: a van beside a bumper LiDAR, a
// fading receiver; LidarNlos.PossibleBusMarksNeedALatePseudorange):
// fewer marks with the check, each undone one saying why.
TEST(Programs, DetectTestsThePossibleBusMarksAgainstThePseudorange) {
  const std::string log = Fresh("van_log");
  ASSERT_EQ(Exec("skygraph_simulate", "--scenario=" + std::string(SKYGRAPH_SOURCE_DIR) +
                                          "/config/scenarios/random_street.flags --seed=8139 --out=" + log)
                .status,
            0);
  const auto nlos_marks = [](const std::string& dir, int* undone) {
    std::istringstream in(ReadAll(dir + "/nlos.csv"));
    int n = 0;
    *undone = 0;
    for (std::string line; std::getline(in, line);) {
      n += line.find(",nlos,") != std::string::npos;
      *undone += line.find(",los,") != std::string::npos && line.find(" m late: kept") != std::string::npos;
    }
    return n;
  };
  const std::string with = Fresh("van_detect"), without = Fresh("van_detect_cn0");
  ASSERT_EQ(Exec("skygraph_detect", "--input=" + log + " --out=" + with).status, 0);
  ASSERT_EQ(Exec("skygraph_detect", "--input=" + log + " --out=" + without + " --nlos_possible_pseudorange_check=false")
                .status,
            0);
  int undone = 0, undone_without = 0;
  const int marks = nlos_marks(with, &undone), marks_without = nlos_marks(without, &undone_without);
  EXPECT_GE(marks_without - marks, 30) << marks_without << " -> " << marks;
  EXPECT_EQ(undone, marks_without - marks);
  EXPECT_EQ(undone_without, 0);
}

// A bus classifier that accepts no bus, given to each program, removes every
// LiDAR mark: the perception flags are passed on, not only echoed.
TEST(Programs, PerceptionFlagsReachSolveDetectAndExperiment) {
  const std::string no_bus = " --bus_length_range_m=30,40 --bus_tall_min_height_m=0";
  const std::string solve = Fresh("solve_no_bus");
  ASSERT_EQ(Exec("skygraph_solve", "--log=" + Log() + " --modes=wls_esf_ne --out=" + solve + no_bus).status, 0);
  const auto j = nlohmann::json::parse(ReadAll(solve + "/summary.json"));
  EXPECT_EQ(j["input"]["nlos_marks_applied"].get<int>(), 0);
  EXPECT_GT(j["nlos"]["blocked"].get<int>(), 0);
  EXPECT_EQ(j["settings"]["perception"]["bus_length_range_m"], "30,40");

  const std::string detect = Fresh("detect_no_bus");
  ASSERT_EQ(Exec("skygraph_detect", "--input=" + Log() + " --out=" + detect).status, 0);
  EXPECT_NE(ReadAll(detect + "/boxes.csv").find(",bus,"), std::string::npos);
  const std::string detect_no = Fresh("detect_no_bus2");
  ASSERT_EQ(Exec("skygraph_detect", "--input=" + Log() + " --out=" + detect_no + no_bus).status, 0);
  EXPECT_EQ(ReadAll(detect_no + "/boxes.csv").find(",bus,"), std::string::npos);

  const std::string experiment = Fresh("experiment_no_bus");
  ASSERT_EQ(Exec("skygraph_experiment", "--log=" + Log() + " --modes=wls_esf,wls_esf_ne --oracle=false --out=" +
                                            experiment + no_bus)
                .status,
            0);
  const auto e = nlohmann::json::parse(ReadAll(experiment + "/summary.json"));
  EXPECT_EQ(e["input"]["nlos_marks_applied"].get<int>(), 0);
  EXPECT_EQ(e["settings"]["perception"]["bus_tall_min_height_m"].get<double>(), 0.0);
  ASSERT_TRUE(e["modes"].contains("wls_esf_ne_paper"));
  ASSERT_TRUE(e["modes"].contains("wls_esf_ne_geometric"));
}

TEST(Programs, DeprecatedAliasesStillWork) {
  const std::string out = Fresh("alias");
  const Result r =
      Exec("skygraph_detect", "--input=" + Log() + " --out=" + out + " --method=paper --match_tolerance_s=0.04 "
                                                                     "--margin_deg=0.3");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("warning: --method is deprecated; use --nlos_method"), std::string::npos) << r.err;
  const std::string flags = ReadAll(out + "/skygraph_detect.flags");
  for (const char* line : {"\n--nlos_method=paper\n", "\n--lidar_match_tolerance_s=0.04\n", "\n--nlos_margin_deg=0.3\n"}) {
    EXPECT_NE(flags.find(line), std::string::npos) << line << flags;
  }
  EXPECT_EQ(flags.find("--margin_deg"), std::string::npos) << "aliases are not settings";
  const Result clash = Exec("skygraph_solve", "--log=" + Log() + " --margin_deg=0.3 --nlos_margin_deg=0.4");
  EXPECT_EQ(clash.status, 2);
  EXPECT_NE(clash.err.find("disagree"), std::string::npos) << clash.err;
}

TEST(Programs, SameFlagNamesAndDefaultsEverywhere) {
  std::map<std::string, std::map<std::string, XmlFlag>> by_program;
  for (const std::string& p : kPrograms) by_program[p] = Flags(p);
  std::map<std::string, std::pair<std::string, XmlFlag>> seen;
  for (const auto& [program, flags] : by_program) {
    for (const auto& [name, f] : flags) {
      const auto it = seen.find(name);
      if (it == seen.end()) {
        seen[name] = {program, f};
        continue;
      }
      EXPECT_EQ(f.type, it->second.second.type) << "--" << name << ": " << program << " vs " << it->second.first;
      EXPECT_EQ(f.default_value, it->second.second.default_value)
          << "--" << name << ": " << program << " vs " << it->second.first;
    }
  }
  // Every perception flag in every program that detects buses (issue 8 part 2).
  std::set<std::string> perception;
  for (const auto& [name, f] : by_program["skygraph_detect"]) {
    if (IsPerception(f)) perception.insert(name);
  }
  EXPECT_GT(perception.size(), 30u);
  for (const char* p : {"skygraph_solve", "skygraph_experiment"}) {
    for (const std::string& name : perception) EXPECT_EQ(by_program[p].count(name), 1u) << p << " lacks --" << name;
  }
  // The experiment takes every flag of skygraph_solve's modules.
  for (const auto& [name, f] : by_program["skygraph_solve"]) {
    if (f.file.rfind("skygraph: skygraph_solve", 0) == 0) continue;  // the program's inputs and outputs
    EXPECT_EQ(by_program["skygraph_experiment"].count(name), 1u) << "skygraph_experiment lacks --" << name;
  }
}

// The flag files of config/ document the defaults: every value they set is
// the compiled-in default (and every flag they name exists).
TEST(ConfigFiles, ValuesEqualTheCompiledInDefaults) {
  const std::vector<std::pair<std::string, std::string>> files = {
      {"skygraph_solve", "config/skygraph_solve.flags"},       {"skygraph_detect", "config/skygraph_detect.flags"},
      {"skygraph_experiment", "config/skygraph_experiment.flags"}, {"skygraph_simulate", "config/skygraph_simulate.flags"},
      {"skygraph_solve", "config/perception.flags"},           {"skygraph_detect", "config/perception.flags"},
      {"skygraph_experiment", "config/perception.flags"}};
  for (const auto& [program, file] : files) {
    const std::vector<std::string> names = FileFlags(file);
    ASSERT_FALSE(names.empty()) << file;
    const std::map<std::string, XmlFlag> flags = Flags(program, "--flagfile=" + file);
    for (const std::string& name : names) {
      const auto it = flags.find(name);
      ASSERT_NE(it, flags.end()) << file << ": --" << name << " is not a flag of " << program;
      EXPECT_EQ(it->second.current, it->second.default_value)
          << file << ": --" << name << "=" << it->second.current << ", compiled-in default " << it->second.default_value;
    }
  }
  // config/perception.flags documents every perception flag.
  const std::vector<std::string> documented = FileFlags("config/perception.flags");
  for (const auto& [name, f] : Flags("skygraph_detect")) {
    if (!IsPerception(f)) continue;
    EXPECT_NE(std::find(documented.begin(), documented.end(), name), documented.end())
        << "config/perception.flags lacks --" << name;
  }
}

}  // namespace
