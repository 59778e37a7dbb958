// The Monte-Carlo experiment (apps/montecarlo.h): Wilson intervals of known
// values, seed ranges, and a run over a few short scenes of the random
// family whose outputs (summary.json, montecarlo.csv, table.txt) read back
// and agree with each other: the "all" category is the overall score, the
// distance, motion, occlusion and view categories partition it (and the
// receivers' C/N0 fading partitions all of it), the per-scene
// rows add up to the totals, and a second run reuses the kept logs.
#include "apps/montecarlo.h"

#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/file_util.h"

namespace skygraph {
namespace {

std::vector<std::vector<std::string>> ReadCsv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) rows.push_back(SplitFields(line, ','));
  return rows;
}

TEST(MonteCarlo, WilsonIntervalsOfKnownValues) {
  const Proportion half{5, 10};
  EXPECT_NEAR(half.low(), 0.2366, 1e-4);
  EXPECT_NEAR(half.high(), 0.7634, 1e-4);
  const Proportion none{0, 10};
  EXPECT_DOUBLE_EQ(none.low(), 0.0);
  EXPECT_NEAR(none.high(), 0.2775, 1e-4);
  const Proportion all{200, 200};
  EXPECT_NEAR(all.low(), 0.9812, 1e-4);
  EXPECT_DOUBLE_EQ(all.high(), 1.0);
  const Proportion empty{0, 0};
  EXPECT_DOUBLE_EQ(empty.low(), 0.0);
  EXPECT_DOUBLE_EQ(empty.high(), 1.0);
}

TEST(MonteCarlo, SeedRanges) {
  uint64_t a = 0, b = 0;
  ASSERT_TRUE(ParseSeedRange("1-200", &a, &b).ok());
  EXPECT_EQ(a, 1u);
  EXPECT_EQ(b, 200u);
  ASSERT_TRUE(ParseSeedRange("17", &a, &b).ok());
  EXPECT_EQ(a, 17u);
  EXPECT_EQ(b, 17u);
  for (const char* bad : {"", "5-3", "a-b", "1-", "-4", "1-2-3"}) {
    const Status st = ParseSeedRange(bad, &a, &b);
    EXPECT_FALSE(st.ok()) << bad;
    EXPECT_NE(st.message().find("expected a seed range"), std::string::npos) << st.message();
  }
}

TEST(MonteCarlo, OptionsAreChecked) {
  MonteCarloOptions o;
  o.scenario = "x.flags";
  o.out_dir = "/tmp/x";
  EXPECT_EQ(o.Validate(), "");
  o.modes = {"wls_esf"};
  EXPECT_NE(o.Validate().find("uses the NLOS marks"), std::string::npos);
  o.modes = {"wls_esf_ne"};
  o.nlos_method = "guess";
  EXPECT_NE(o.Validate().find("unknown NLOS method"), std::string::npos);
  o.nlos_method = "paper";
  o.distance_bins_m = {5.0, 2.0};
  EXPECT_NE(o.Validate().find("ascending"), std::string::npos);
}

TEST(MonteCarlo, FewScenesProduceConsistentTables) {
  MonteCarloOptions o;
  o.scenario = std::string(SKYGRAPH_SOURCE_DIR) + "/config/scenarios/random_street.flags";
  o.set = {"duration_s=5", "lidar_azimuth_step_deg=0.8"};
  o.first_seed = 4;
  o.last_seed = 6;
  o.out_dir = ::testing::TempDir() + "/montecarlo";
  o.min_visible_points = 50;
  ASSERT_EQ(std::system(("rm -rf " + o.out_dir).c_str()), 0);
  auto s = RunMonteCarlo(o, nullptr);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(s->scenes.size(), 3u);
  EXPECT_EQ(s->scans, 3 * 50);
  EXPECT_GT(s->nlos_blocked, 0);  // these seeds have bus-blocked satellites
  // "all" is the overall score of the solve runs.
  const NlosCategory& all = s->categories[0];
  ASSERT_EQ(all.name, "all");
  EXPECT_EQ(all.true_positive, s->nlos_true_positive);
  EXPECT_EQ(all.true_positive + all.false_positive, s->nlos_marked);
  EXPECT_EQ(all.true_positive + all.false_negative, s->nlos_blocked);
  // Partitions of what belongs to a bus (everything but "no bus in range" and unattributed rows).
  const auto total = [&](std::initializer_list<int> cats, int NlosCategory::*field) {
    int n = 0;
    for (int c : cats) n += s->categories[c].*field;
    return n;
  };
  ASSERT_EQ(s->categories.size(), 22u);
  const NlosCategory& no_bus = s->categories[17];
  ASSERT_EQ(no_bus.name, "no bus in range");
  EXPECT_EQ(no_bus.true_positive + no_bus.false_negative, 0);  // blocked satellite-epochs always have their bus
  EXPECT_EQ(s->blocked_unattributed, 0);
  for (int NlosCategory::*field : {&NlosCategory::true_positive, &NlosCategory::false_positive,
                                   &NlosCategory::false_negative}) {
    const int owned = all.*field - no_bus.*field;
    EXPECT_EQ(total({1, 2, 3}, field), owned);
    EXPECT_EQ(total({4, 5}, field), owned);
    EXPECT_EQ(total({6, 7}, field), owned);
    EXPECT_EQ(total({8, 9}, field), owned);
    EXPECT_EQ(total({10, 11}, field), owned);
    EXPECT_EQ(total({12, 13, 14}, field), owned);  // the LiDAR's mount
    EXPECT_EQ(total({15, 16}, field), owned);      // the bus visible in the epoch's scan or hidden
    EXPECT_EQ(total({18, 19}, field), all.*field);  // the scene's receiver: every satellite-epoch
    EXPECT_EQ(total({20, 21}, field), owned);      // seen as a truck or beyond one: every bus has its points' extent
  }
  int missed = 0;
  for (const auto& [reason, n] : s->missed_by_reason) missed += n;
  EXPECT_EQ(missed, all.false_negative);  // every miss has its reason
  EXPECT_EQ(s->categories[18].name, "C/N0 fade < 2.5 dB");
  EXPECT_EQ(s->categories[19].name, "C/N0 fade >= 2.5 dB");
  EXPECT_EQ(s->categories[12].name, "LiDAR tripod");
  EXPECT_EQ(s->categories[16].name, "bus hidden");
  EXPECT_EQ(s->categories[20].name, "seen as a truck");
  EXPECT_EQ(s->categories[21].name, "seen beyond a truck");
  // Detection: the distance bins add up to the per-scene counts.
  int trials = 0, found = 0, scene_trials = 0, scene_found = 0, false_buses = 0;
  for (const DetectionBin& b : s->by_distance) trials += b.detected.trials, found += b.detected.successes;
  for (const SceneResult& r : s->scenes) {
    scene_trials += r.bus_scans;
    scene_found += r.bus_scans_detected;
    false_buses += r.false_buses;
    EXPECT_FALSE(r.reused_log);
    EXPECT_EQ(r.scans, 50);
  }
  EXPECT_GT(scene_trials, 0);
  EXPECT_EQ(trials, scene_trials);
  EXPECT_EQ(found, scene_found);
  EXPECT_EQ(false_buses, s->false_buses);
  EXPECT_EQ(s->by_category[0].detected.trials, s->within_8m.trials);
  // Every bus scored for detection has points, so it is seen as a truck or beyond one.
  EXPECT_EQ(s->by_category[20].detected.trials + s->by_category[21].detected.trials, s->within_8m.trials);
  // The buses the NLOS decision held at the epochs: the scenes add up, every
  // served epoch is scored, and the mount categories partition "all".
  int checks = 0, held = 0;
  for (const SceneResult& r : s->scenes) checks += r.epoch_bus_checks, held += r.epoch_bus_held;
  EXPECT_GT(checks, 0);
  EXPECT_EQ(checks, s->epoch_within_8m.trials);
  EXPECT_EQ(held, s->epoch_within_8m.successes);
  EXPECT_EQ(s->epoch_by_category[0].detected.trials, s->epoch_within_8m.trials);
  EXPECT_EQ(s->epoch_by_category[12].detected.trials + s->epoch_by_category[13].detected.trials +
                s->epoch_by_category[14].detected.trials,
            s->epoch_within_8m.trials);
  EXPECT_EQ(s->served_epochs, s->lidar_epochs);
  EXPECT_LE(s->epoch_false_buses, s->epoch_buses);
  EXPECT_LE(s->epoch_false_buses_within_8m, s->epoch_buses_within_8m);
  EXPECT_LE(s->epoch_buses_within_8m, s->epoch_buses);
  int not_held = 0;
  for (const auto& [why, n] : s->epoch_missed_by_history) {
    EXPECT_NE(why.find(" [LiDAR "), std::string::npos) << why;
    not_held += n;
  }
  EXPECT_EQ(not_held, s->epoch_within_8m.trials - s->epoch_within_8m.successes);  // every bus not held has its history
  for (const char* seed : {"0004", "0005", "0006"}) {
    const auto rows = ReadCsv(o.out_dir + "/scenes/seed_" + seed + "/solve/epoch_buses.csv");
    ASSERT_FALSE(rows.empty());
    ASSERT_EQ(rows[0].size(), 12u);
    EXPECT_EQ(rows[0][3], "kind");
    for (size_t i = 1; i < rows.size(); ++i) {
      const std::string& kind = rows[i][3];
      EXPECT_TRUE(kind == "tracked" || kind == "backward" || kind == "possible") << kind;  // tracking is on
    }
  }
  // Every miss within 8 m is counted under a reason, and every miss and
  // false bus is a row of its scene's misses.csv.
  int missed_8m = 0;
  for (const auto& [reason, n] : s->miss_reasons) {
    EXPECT_EQ(reason.find_first_of("0123456789"), std::string::npos) << reason;  // numbers are N
    missed_8m += n;
  }
  EXPECT_EQ(missed_8m, s->within_8m.trials - s->within_8m.successes);
  int false_by_evidence = 0;
  for (const auto& [evidence, n] : s->false_bus_evidence) false_by_evidence += n;
  EXPECT_EQ(false_by_evidence, s->false_buses);
  // The false marks, by what the simulator says of each signal, add up to the false marks.
  int false_marks = 0;
  for (const auto& [state, n] : s->false_marks_by_signal) {
    EXPECT_NE(state, "") << n;
    false_marks += n;
  }
  EXPECT_EQ(false_marks, all.false_positive);
  // The fix's precision counts the marks on any NLOS signal: the bus's true
  // marks and the false ones that a building or a vehicle blocks.
  int nlos_false = 0;
  for (const auto& [state, n] : s->false_marks_by_signal) nlos_false += state.rfind("nlos_", 0) == 0 ? n : 0;
  const Proportion fix = s->SignalPrecision();
  EXPECT_EQ(fix.trials, s->nlos_marked);
  EXPECT_EQ(fix.successes, s->nlos_true_positive + nlos_false);
  int false_by_reason = 0;
  for (const auto& [reason, n] : s->false_marks_by_reason) {
    EXPECT_NE(reason.find(" ["), std::string::npos) << reason;  // with the signal's state
    false_by_reason += n;
  }
  EXPECT_EQ(false_by_reason, all.false_positive);
  int miss_rows = 0, false_rows = 0;
  for (const char* seed : {"0004", "0005", "0006"}) {
    const auto miss = ReadCsv(o.out_dir + "/scenes/seed_" + seed + "/misses.csv");
    ASSERT_FALSE(miss.empty());
    ASSERT_EQ(miss[0].size(), 17u);
    EXPECT_EQ(miss[0][1], "what");
    EXPECT_EQ(miss[0][16], "reason");
    for (size_t i = 1; i < miss.size(); ++i) {
      miss_rows += miss[i][1] == "missed";
      false_rows += miss[i][1] == "false_bus";
      EXPECT_FALSE(miss[i][16].empty());
    }
  }
  EXPECT_EQ(miss_rows, scene_trials - scene_found);
  EXPECT_EQ(false_rows, s->false_buses);

  // The outputs read back (summary.json parsed with nlohmann-json).
  const nlohmann::json json = nlohmann::json::parse(ReadWholeFile(o.out_dir + "/summary.json"));
  const nlohmann::json& nlos = json.at("nlos");
  EXPECT_EQ(nlos.at("marked").get<int>(), s->nlos_marked);
  EXPECT_EQ(nlos.at("blocked").get<int>(), s->nlos_blocked);
  EXPECT_EQ(nlos.at("true_positive").get<int>(), s->nlos_true_positive);
  EXPECT_NEAR(nlos.at("recall").get<double>(), static_cast<double>(s->nlos_true_positive) / s->nlos_blocked, 1e-9);
  EXPECT_LE(nlos.at("recall_low").get<double>(), nlos.at("recall").get<double>());
  EXPECT_GE(nlos.at("recall_high").get<double>(), nlos.at("recall").get<double>());
  EXPECT_EQ(json.at("scenes").get<int>(), 3);
  EXPECT_EQ(json.at("nlos_signal_precision").at("successes").get<int>(), fix.successes);
  EXPECT_TRUE(json.at("nlos_categories").contains("bus < 3 m"));
  EXPECT_TRUE(json.at("nlos_categories").contains("end-on"));
  EXPECT_EQ(json.at("detection").at("by_distance").size(), o.distance_bins_m.size() - 1);
  EXPECT_EQ(json.at("detection").at("within_8m").at("trials").get<int>(), s->within_8m.trials);
  EXPECT_EQ(json.at("detection_at_epochs").at("within_8m").at("trials").get<int>(), s->epoch_within_8m.trials);
  EXPECT_EQ(json.at("detection_at_epochs").at("held_false_buses").get<int>(), s->epoch_false_buses);
  EXPECT_TRUE(json.at("modes").contains("wls_esf_ne"));
  const auto rows = ReadCsv(o.out_dir + "/montecarlo.csv");
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0][0], "seed");
  EXPECT_EQ(rows[1][0], "4");
  EXPECT_EQ(rows[1][1], "random_street_4");
  int blocked = 0;
  for (size_t i = 1; i < rows.size(); ++i) blocked += std::stoi(rows[i][10]);
  EXPECT_EQ(blocked, s->nlos_blocked);
  ASSERT_GE(rows[0].size(), 2u);
  EXPECT_EQ(rows[0][rows[0].size() - 2], "epoch_bus_checks");
  EXPECT_EQ(rows[0].back(), "epoch_bus_held");
  const std::string table = ReadWholeFile(o.out_dir + "/table.txt");
  EXPECT_NE(table.find("precision [95% Wilson]"), std::string::npos);
  EXPECT_NE(table.find("within 8 m"), std::string::npos);
  EXPECT_EQ(table, FormatMonteCarloTables(o, s.value()));
  // The scans are gone (not kept), so a second run simulates again; with
  // keep_scans the third run reuses the logs and scores the same.
  EXPECT_FALSE(IsFile(o.out_dir + "/scenes/seed_0004/log/lidar/000000.pcd"));
  o.keep_scans = true;
  auto second = RunMonteCarlo(o, nullptr);
  ASSERT_TRUE(second.ok()) << second.message();
  EXPECT_FALSE(second->scenes[0].reused_log);
  auto third = RunMonteCarlo(o, nullptr);
  ASSERT_TRUE(third.ok()) << third.message();
  EXPECT_TRUE(third->scenes[0].reused_log);
  EXPECT_EQ(third->nlos_true_positive, s->nlos_true_positive);
  EXPECT_EQ(third->within_8m.successes, s->within_8m.successes);
}

TEST(MonteCarlo, NotAFamilyIsAnError) {
  MonteCarloOptions o;
  o.scenario = std::string(SKYGRAPH_SOURCE_DIR) + "/config/scenarios/busstop_static.flags";
  o.out_dir = ::testing::TempDir() + "/montecarlo_bad";
  auto s = RunMonteCarlo(o, nullptr);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("not a scene family"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace skygraph
