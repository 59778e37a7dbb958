// The hand-made sweep of the collect and report tests: run directories
// with summary.json files written by hand with known numbers (no
// skygraph_solve runs), one run failed with a known error.
#pragma once

#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "apps/sweep/runner.h"
#include "apps/sweep/sweep_plan.h"
#include "core/file_util.h"
#include "test/sweep/sweep_fixtures.h"

namespace skygraph::testing {

using sweep::RunRecord;
using sweep::RunState;
using sweep::SweepOptions;
using sweep::SweepPlan;

// A summary.json with the keys --collect reads (docs/skygraph_solve.md).
inline nlohmann::ordered_json SummaryMode(double rms_3d, bool truth, double solver_time_s = 0.5) {
  nlohmann::ordered_json m = {
      {"epochs", 100}, {"solved", 99}, {"availability", 0.99}, {"solver_time_s", solver_time_s}};
  if (truth) {
    m["truth_epochs"] = 90;
    m["error_3d_m"] = {{"mean", rms_3d - 0.5}, {"rms", rms_3d}, {"p95", 2 * rms_3d}};
    m["error_h_m"] = {{"mean", 0.1}, {"rms", rms_3d / 3}, {"p95", 0.5}};
  }
  return m;
}

inline void WriteSummary(const std::string& run_dir, const nlohmann::ordered_json& modes,
                         const nlohmann::ordered_json& nlos = nullptr) {
  nlohmann::ordered_json s = {{"modes", modes}, {"input", {{"epochs", 100}}}};
  if (!nlos.is_null()) s["nlos"] = nlos;
  std::ofstream(run_dir + "/summary.json") << s.dump(1);
}

// Two logs x a=1,2,3, modes window and fgo. A: a=1 window 3 fgo 2, a=2
// window 1 fgo 1, a=3 failed. B: window 1, 1, 3; fgo without truth.
inline SweepPlan HandMadeSweep(const std::string& out) {
  SweepOptions o;
  const std::string logs = FreshDir("hand_logs");
  EXPECT_TRUE(MakeDirs(logs + "/A") && MakeDirs(logs + "/B"));
  o.logs = {{"A", logs + "/A", false}, {"B", logs + "/B", false}};
  o.grid = {{"a", {"1", "2", "3"}}};
  o.modes = "window,fgo";
  o.out_dir = out;
  o.base_dir = "/";
  o.solve_bin = "/bin/false";
  const SweepPlan plan = Expand(o);
  EXPECT_TRUE(WritePlan(plan).ok());
  WriteSummary(plan.RunDir(plan.runs[0]), {{"window", SummaryMode(3, true)}, {"fgo", SummaryMode(2, true)}});
  WriteSummary(plan.RunDir(plan.runs[1]), {{"window", SummaryMode(1, true)}, {"fgo", SummaryMode(1, true)}});
  RunRecord failed;
  failed.state = RunState::kFailed;
  failed.exit_status = 1;
  failed.error = "obs.rnx:12: epoch announces 14 satellites, found 12";
  EXPECT_TRUE(WriteRunRecord(plan.RunDir(plan.runs[2]), failed).ok());
  const nlohmann::ordered_json nlos = {{"precision", 0.75}, {"recall", 0.5}};
  WriteSummary(plan.RunDir(plan.runs[3]), {{"window", SummaryMode(1, true, 0.25)}, {"fgo", SummaryMode(0, false)}},
               nlos);
  WriteSummary(plan.RunDir(plan.runs[4]), {{"window", SummaryMode(1, true)}, {"fgo", SummaryMode(0, false)}}, nlos);
  WriteSummary(plan.RunDir(plan.runs[5]), {{"window", SummaryMode(3, true)}, {"fgo", SummaryMode(0, false)}}, nlos);
  return plan;
}

}  // namespace skygraph::testing
