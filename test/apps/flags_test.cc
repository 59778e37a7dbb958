// The flag groups (apps/flags/): defaults read from the structs, every
// flag's text read back to the same struct, values reaching the fields,
// errors naming the flag, the composed configs, the effective settings.
#include <string>
#include <vector>

#include <gflags/gflags.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "apps/flags/graph_flags.h"
#include "apps/flags/lidar_nlos_flags.h"
#include "apps/flags/measurement_flags.h"
#include "apps/flags/perception_flags.h"
#include "apps/flags/program.h"
#include "apps/flags/simulation_flags.h"
#include "apps/flags/snapshot_flags.h"
#include "apps/flags/solve_flags.h"

namespace skygraph::flags {
namespace {

// Every group of every program, registered once in this test binary.
std::vector<const FlagGroupBase*> AllGroups() {
  static const std::vector<const FlagGroupBase*> groups = [] {
    std::vector<const FlagGroupBase*> g = Concat(Concat(SolveFlagGroups(), LidarMarkFlagGroups()), {&ScenarioFlags()});
    for (const FlagGroupBase* x : g) x->Register();
    return g;
  }();
  return groups;
}

void Set(const std::string& name, const std::string& value) {
  AllGroups();
  ASSERT_FALSE(gflags::SetCommandLineOption(name.c_str(), value.c_str()).empty()) << name << "=" << value;
}

TEST(FormatNumber, ShortestExactText) {
  EXPECT_EQ(FormatNumber(20.0), "20");
  EXPECT_EQ(FormatNumber(0.1), "0.1");
  EXPECT_EQ(FormatNumber(-2.5), "-2.5");
  EXPECT_EQ(FormatNumber(12.8), "12.8");
  EXPECT_EQ(FormatNumber(0.06f), "0.06");
  EXPECT_EQ(FormatNumber(1e6), "1e+06");
  EXPECT_EQ(GflagsText(FlagValue(0.1)), "0.10000000000000001");  // what gflags writes, the .pos headers' text
}

TEST(FlagGroup, DefaultsAreTheStructDefaults) {
  // A float field is a double flag whose value prints as the float's text.
  const FlagGroupBase& ground = GroundFlags();
  ASSERT_EQ(ground.flags()[2].name, "ground_slope");
  EXPECT_EQ(std::get<double>(ground.flags()[2].default_value), 0.06);
  EXPECT_EQ(static_cast<float>(std::get<double>(ground.flags()[2].default_value)), perception::GroundOptions{}.slope);
  EXPECT_EQ(std::get<double>(SnapshotFlags().flags()[0].default_value), SnapshotOptions{}.elevation_mask_deg);
  EXPECT_EQ(std::get<int32_t>(GraphFlags().flags()[0].default_value), GraphOptions{}.window_epochs);
  EXPECT_EQ(std::get<std::string>(BusSizeFlags().flags()[0].default_value), "12.8,2.5,4.4");
  EXPECT_EQ(std::get<std::string>(CropFlags().flags()[0].default_value), "");  // no ego box: the rig.flags one
  EXPECT_EQ(std::get<std::string>(MeasurementFlags().flags()[0].default_value), "G,R,E,C,J");
  EXPECT_EQ(std::get<std::string>(SolveRunFlags().flags()[0].default_value), "ls,ls_esf,wls_esf,wls_esf_ne");
}

// Each flag's default text, parsed as a user's value would be, gives the
// default struct back: format and parse agree for every flag of every group.
TEST(FlagGroup, EveryDefaultTextReadsBackToTheDefault) {
  gflags::FlagSaver saver;
  for (const FlagGroupBase* g : AllGroups()) {
    for (size_t i = 0; i < g->flags().size(); ++i) {
      const FlagGroupBase::Flag& f = g->flags()[i];
      Set(f.name, ReadableText(f.default_value));
      EXPECT_EQ(g->Current(i), f.default_value) << "--" << f.name;
    }
  }
  auto config = SolveConfigFromFlags(false);
  ASSERT_TRUE(config.ok()) << config.message();
  const SolveConfig defaults;
  EXPECT_EQ(SolveRunFlags().Values(config.value()), SolveRunFlags().Values(defaults));
  EXPECT_EQ(GraphFlags().Values(config->graph), GraphFlags().Values(GraphOptions{}));
  EXPECT_EQ(MeasurementFlags().Values(config->measurement), MeasurementFlags().Values(MeasurementOptions{}));
  EXPECT_EQ(SnapshotFlags().Values(config->snapshot), SnapshotFlags().Values(SnapshotOptions{}));
  EXPECT_EQ(CropFlags().Values(config->lidar.detector.crop), CropFlags().Values(perception::CropOptions{}));
  EXPECT_EQ(BusClassFlags().Values(config->lidar.detector.bus), BusClassFlags().Values(perception::BusClassOptions{}));
}

TEST(FlagGroup, ValuesReachTheFields) {
  gflags::FlagSaver saver;
  Set("cluster_tolerance_m", "0.7");
  Set("bus_length_range_m", "9,13.5");
  Set("ego_box_m", "-1,-1.5,-2,1,1.5,2");
  Set("cluster_method", "pcl");
  Set("ground_mode_range_m", "3,20");
  auto d = DetectorOptionsFromFlags();
  ASSERT_TRUE(d.ok()) << d.message();
  EXPECT_EQ(d->cluster.tolerance_m, 0.7f);
  EXPECT_EQ(d->bus.min_length_m, 9.0);
  EXPECT_EQ(d->bus.max_length_m, 13.5);
  ASSERT_TRUE(d->crop.ego_box.has_value());
  EXPECT_EQ(d->crop.ego_box->min_m.y(), -1.5f);
  EXPECT_EQ(d->crop.ego_box->max_m.z(), 2.0f);
  EXPECT_EQ(d->cluster_method, perception::ClusterMethod::kPcl);
  EXPECT_EQ(d->ground.mode_min_range_m, 3.0f);
  EXPECT_EQ(d->ground.mode_max_range_m, 20.0f);

  Set("sigma0_m", "2.5");  // one flag, both weightings
  Set("motion", "none");
  Set("systems", "G,C");
  Set("exclude_sats", "G23,C07");
  Set("sat_csv", "true");
  auto c = SolveConfigFromFlags(false);
  ASSERT_TRUE(c.ok()) << c.message();
  EXPECT_EQ(c->snapshot.paper.sigma0_m, 2.5);
  EXPECT_EQ(c->snapshot.equal_sigma_m, 2.5);
  EXPECT_FALSE(c->graph.use_motion);
  EXPECT_TRUE(c->measurement.systems[static_cast<int>(GnssSystem::kBeidou)]);
  EXPECT_FALSE(c->measurement.systems[static_cast<int>(GnssSystem::kGalileo)]);
  ASSERT_EQ(c->exclude_sats.size(), 2u);
  EXPECT_EQ(c->exclude_sats[1], SatId(GnssSystem::kBeidou, 7));
  EXPECT_EQ(c->formats, (std::vector<std::string>{"pos", "csv", "sats"}));
}

TEST(FlagGroup, ErrorsNameTheFlagAndItsText) {
  gflags::FlagSaver saver;
  Set("bus_size_m", "12,2");
  EXPECT_EQ(DetectorOptionsFromFlags().message(), "--bus_size_m=12,2: expected 3 comma-separated numbers");
  Set("bus_size_m", "12.8,2.5,4.4");
  Set("weighting", "huber");
  EXPECT_EQ(SnapshotOptionsFromFlags().message(), "--weighting=huber: expected paper, rtklib or equal");
  Set("systems", "G,X");
  EXPECT_EQ(MeasurementOptionsFromFlags().message(), "--systems=G,X: unknown system 'X' (G R E C J)");
  Set("window_epochs", "0");  // the module's own Validate()
  EXPECT_EQ(GraphOptionsFromFlags().message(), "graph: window_epochs must be at least 1");
  Set("window_epochs", "10");
  Set("fgo_segment_epochs", "30");
  Set("fgo_segment_overlap_epochs", "30");
  EXPECT_EQ(GraphOptionsFromFlags().message(),
            "graph: fgo_segment_overlap_epochs (30) must be less than fgo_segment_epochs (30)");
  Set("fgo_segment_epochs", "-5");
  EXPECT_EQ(GraphOptionsFromFlags().message(), "graph: fgo_segment_epochs must be >= 0 (0: one batch)");
  Set("max_range_m", "nan");
  EXPECT_EQ(DetectorOptionsFromFlags().message(), "--max_range_m=nan: expected a finite number");
  Set("nlos_method", "oracle");
  EXPECT_EQ(LidarMarkOptionsFromFlags(45.0).message(), "--nlos_method=oracle: expected auto, geometric, paper or none");
}

TEST(LidarMarkFlags, MethodAndTableOneThreshold) {
  gflags::FlagSaver saver;
  auto marks = LidarMarkOptionsFromFlags(40.0);
  ASSERT_TRUE(marks.ok()) << marks.message();
  EXPECT_EQ(marks->nlos_method, "auto");
  EXPECT_EQ(marks->marker.method, LidarNlosOptions{}.method);
  EXPECT_EQ(marks->marker.los.paper.snr_threshold_dbhz, 40.0);  // Algorithm 2's SNR_threshold is eq. (8)'s T
  EXPECT_FALSE(marks->marker.antenna_in_lidar_m.has_value());
  Set("nlos_method", "paper");
  Set("antenna_in_lidar_m", "0.1,0,0.35");
  Set("static_heading_deg", "130");
  marks = LidarMarkOptionsFromFlags(45.0);
  ASSERT_TRUE(marks.ok()) << marks.message();
  EXPECT_EQ(marks->marker.method, "paper");
  EXPECT_EQ(*marks->marker.antenna_in_lidar_m, Eigen::Vector3d(0.1, 0, 0.35));
  EXPECT_EQ(*marks->marker.static_heading_deg, 130.0);
  // Issue 8: the rig overrides of the detector, the moving-scene options and the tracker.
  EXPECT_FALSE(marks->marker.detector.crop.ego_box.has_value());  // default: the log's rig.flags
  EXPECT_FALSE(marks->marker.detector.crop.blind_radius_m.has_value());
  EXPECT_TRUE(marks->marker.track);
  Set("lidar_model", "VLP-16");
  Set("lidar_blind_radius_m", "0.6");
  Set("lidar_track", "false");
  Set("lidar_deskew", "false");
  Set("course_min_speed_mps", "1.5");
  Set("track_gate_m", "2.5");
  Set("vis_column_deg", "0.25");
  Set("merge_max_gap_m", "4");
  Set("bus_cut_min_length_m", "9");
  marks = LidarMarkOptionsFromFlags(45.0);
  ASSERT_TRUE(marks.ok()) << marks.message();
  EXPECT_EQ(marks->marker.detector.lidar_model, "VLP-16");
  EXPECT_EQ(*marks->marker.detector.crop.blind_radius_m, 0.6f);
  EXPECT_FALSE(marks->marker.track);
  EXPECT_FALSE(marks->marker.deskew);
  EXPECT_EQ(marks->marker.course_min_speed_mps, 1.5);
  EXPECT_EQ(marks->marker.tracker.gate_m, 2.5);
  EXPECT_EQ(marks->marker.detector.visibility.column_deg, 0.25);
  EXPECT_EQ(marks->marker.detector.merge.max_gap_m, 4.0);
  EXPECT_EQ(marks->marker.detector.bus.cut_min_length_m, 9.0);
  Set("track_gate_m", "0");  // the tracker's own Validate()
  EXPECT_FALSE(LidarMarkOptionsFromFlags(45.0).ok());
  Set("track_gate_m", "3");

  // auto: geometric with a log's lidar/, none without.
  Set("nlos_method", "auto");
  EXPECT_EQ(SolveConfigFromFlags(true)->nlos_method, "geometric");
  EXPECT_EQ(SolveConfigFromFlags(false)->nlos_method, "");
  Set("nlos_method", "none");
  EXPECT_EQ(SolveConfigFromFlags(true)->nlos_method, "");
}

TEST(Settings, HeaderLinesFlagFileAndJson) {
  gflags::FlagSaver saver;
  Set("accel_psd_v", "0.1");
  const std::vector<std::string> lines = SettingLines({&GraphFlags(), &LosFlags()});
  ASSERT_EQ(lines.size(), GraphFlags().flags().size() + LosFlags().flags().size());
  EXPECT_TRUE(std::is_sorted(lines.begin(), lines.end()));
  EXPECT_NE(std::find(lines.begin(), lines.end(), "--accel_psd_v=0.10000000000000001"), lines.end());

  const Program program{"test", "purpose", "usage", {&GraphFlags(), &ClusterFlags()}};
  const std::string file = EffectiveFlagFile(program);
  EXPECT_NE(file.find("# " + GraphFlags().title() + "\n--window_epochs=10\n"), std::string::npos) << file;
  EXPECT_NE(file.find("--accel_psd_v=0.1\n"), std::string::npos) << file;

  Set("cluster_tolerance_m", "0.75");
  const nlohmann::ordered_json j = SettingsJson({&GraphFlags(), &ClusterFlags(), &LidarMarkFlags()});
  EXPECT_EQ(j["graph"]["window_epochs"], 10);
  EXPECT_EQ(j["graph"]["marginalize"], true);
  EXPECT_EQ(j["perception"]["cluster_tolerance_m"], 0.75);
  EXPECT_EQ(j["perception"]["nlos_method"], "auto");
}

TEST(Help, GroupsInOrderWithDefaultsAndAliases) {
  const Program program{"prog", "does things", "prog --a=1\nprog --b=2", {&ClusterFlags(), &LosFlags()}};
  const std::string help = HelpText(program);
  EXPECT_EQ(help.rfind("prog: does things\n\nusage:\n  prog --a=1\n  prog --b=2\n", 0), 0u) << help;
  const size_t cluster = help.find(ClusterFlags().title());
  const size_t los = help.find(LosFlags().title());
  ASSERT_NE(cluster, std::string::npos);
  ASSERT_NE(los, std::string::npos);
  EXPECT_LT(cluster, los);
  EXPECT_NE(help.find("  --cluster_tolerance_m=0.5  (double)\n      Algorithm 1 search radius, metres\n"),
            std::string::npos)
      << help;
  EXPECT_NE(help.find("  --margin_deg = --nlos_margin_deg\n"), std::string::npos) << help;
}

TEST(ScenarioFlags, FileOverridesSeedAndErrors) {
  gflags::FlagSaver saver;
  Set("scenario", "config/scenarios/open_sky.flags");
  Set("set", "duration_s=30|lidar=false");
  Set("seed", "7");
  auto o = ScenarioFromFlags(SKYGRAPH_SOURCE_DIR);  // found in the source tree from any directory
  ASSERT_TRUE(o.ok()) << o.message();
  EXPECT_EQ(o->duration_s, 30.0);
  EXPECT_FALSE(o->lidar);
  EXPECT_EQ(o->seed, 7u);
  Set("set", "duration_s=-3");
  EXPECT_FALSE(ScenarioFromFlags(SKYGRAPH_SOURCE_DIR).ok());
  Set("set", "");
  Set("scenario", "/nonexistent/scenario.flags");
  EXPECT_NE(ScenarioFromFlags(SKYGRAPH_SOURCE_DIR).message().find("/nonexistent/scenario.flags"), std::string::npos);
}

}  // namespace
}  // namespace skygraph::flags
