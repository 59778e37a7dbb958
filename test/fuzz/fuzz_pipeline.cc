// A fuzzed observation file through the solve chain with a fixed real
// navigation file (UrbanNav TST: HKSC GPS + BeiDou of 2019-04-28 from
// ../shared/data): RinexObsReader -> BuildMeasurementSet -> the four snapshot
// modes -> the sliding-window graph solver. Every usable solution is finite.
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/measurement.h"
#include "core/rinex_nav.h"
#include "core/rinex_obs.h"
#include "core/snapshot_solver.h"
#include "factors/graph_solver.h"
#include "test/fuzz/fuzz_target.h"

namespace {

constexpr int kMaxEpochs = 20;  // epochs solved per input (bounds the time of one run)

const skygraph::NavData* Nav() {
  static const skygraph::NavData* nav = [] {
    const std::string dir = skygraph::fuzz::SharedDataPath("gnss/hk_tst_ublox_m8t_20190428/");
    auto r = skygraph::ReadRinexNavFiles({dir + "hksc1180.19n", dir + "hksc1180.19b"});
    if (!r.ok()) {
      std::fprintf(stderr, "fuzz_pipeline: needs the shared data: %s\n", r.message().c_str());
      std::abort();
    }
    return new skygraph::NavData(std::move(r.value()));
  }();
  return nav;
}

void CheckSolution(const skygraph::EpochSolution& s, const std::string& what) {
  if (!s.usable) return;
  FUZZ_CHECK(s.pos_ecef_m.allFinite() && s.cov_ecef_m2.allFinite() && std::isfinite(s.gdop) &&
                 std::isfinite(s.residual_rms_m),
             what + " at " + s.time.ToString() + ": usable solution with a non-finite value");
  for (const skygraph::SatReport& r : s.sats) {
    FUZZ_CHECK(std::isfinite(r.residual_m) && std::isfinite(r.sigma_m), what + ": non-finite satellite report");
  }
}

}  // namespace

SKYGRAPH_FUZZ_TARGET_SHARED_DATA(pipeline) {
  using namespace skygraph;
  const NavData& nav = *Nav();
  const std::string path = fuzz::WriteTempFile(data, size, "_pipeline.obs");
  auto reader = RinexObsReader::Open(path);
  if (!reader.ok()) return 0;
  RinexObsReader& obs = *reader.value();
  const MeasurementOptions mopt;
  std::vector<SnapshotSolver> solvers;
  for (const SnapshotMode mode : {SnapshotMode::kLs, SnapshotMode::kLsEsf, SnapshotMode::kWlsEsf,
                                  SnapshotMode::kWlsEsfNe}) {
    SnapshotOptions o;
    o.mode = mode;
    solvers.emplace_back(o);
  }
  std::vector<Eigen::Vector3d> last(solvers.size(), obs.header().approx_position_ecef_m);
  GraphOptions g;
  g.window_epochs = 3;
  WindowSolver window(g, nav, mopt);
  Eigen::Vector3d window_last = obs.header().approx_position_ecef_m;
  ObsEpoch epoch;
  for (int k = 0; k < kMaxEpochs && obs.Next(&epoch); ++k) {
    const MeasurementSet set = BuildMeasurementSet(epoch, nav, mopt);
    FUZZ_CHECK(set.meas.size() == epoch.sats.size(), "a satellite was dropped from the measurement set");
    for (size_t i = 0; i < solvers.size(); ++i) {
      MeasurementSet copy = set;
      const EpochSolution s = solvers[i].Solve(nav, mopt, last[i], &copy);
      CheckSolution(s, SnapshotModeName(solvers[i].options().mode));
      if (s.usable) last[i] = s.pos_ecef_m;
    }
    MeasurementSet graph_set = set;
    const EpochSolution snap = solvers[2].Solve(nav, mopt, window_last, &graph_set);
    if (snap.usable) window_last = snap.pos_ecef_m;
    for (const GraphEpochSolution& w : window.AddEpoch(graph_set, snap)) {
      CheckSolution(w.sol, "window");
      if (w.sol.usable) FUZZ_CHECK(w.vel_ecef_mps.allFinite() && std::isfinite(w.clock_drift_mps), "window velocity");
    }
  }
  for (const GraphEpochSolution& w : window.Flush()) CheckSolution(w.sol, "window flush");
  return 0;
}
