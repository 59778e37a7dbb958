#include "apps/graph_solve_modes.h"

#include <utility>

namespace skygraph {
namespace {

std::vector<ModeEpoch> FromGraphs(const std::vector<GraphEpochSolution>& out) {
  std::vector<ModeEpoch> epochs;
  epochs.reserve(out.size());
  for (const GraphEpochSolution& g : out) epochs.push_back(FromGraph(g));
  return epochs;
}

}  // namespace

WindowSolveMode::WindowSolveMode(const GraphOptions& graph, const SnapshotOptions& init, const NavData& nav,
                                 const MeasurementOptions& measurement, const Eigen::Vector3d& start_ecef_m)
    : init_(init, nav, measurement, start_ecef_m), window_(graph, nav, measurement) {}

std::vector<ModeEpoch> WindowSolveMode::AddEpoch(MeasurementSet* set) {
  MeasurementSet graph_set = *set;
  const EpochSolution snapshot = init_.Solve(&graph_set);
  return FromGraphs(window_.AddEpoch(graph_set, snapshot));
}

std::vector<ModeEpoch> WindowSolveMode::Finish() { return FromGraphs(window_.Flush()); }

BatchSolveMode::BatchSolveMode(const GraphOptions& graph, const SnapshotOptions& init, const NavData& nav,
                               const MeasurementOptions& measurement, const Eigen::Vector3d& start_ecef_m)
    : init_(init, nav, measurement, start_ecef_m),
      batch_(graph, nav, measurement),
      final_scale_(measurement.dual_iono.fgo_final_scale) {}

std::vector<ModeEpoch> BatchSolveMode::AddEpoch(MeasurementSet* set) {
  MeasurementSet graph_set = *set;
  const EpochSolution snapshot = init_.Solve(&graph_set);
  return FromGraphs(batch_.AddEpoch(graph_set, snapshot));
}

std::vector<ModeEpoch> BatchSolveMode::Finish() {
  if (final_scale_ && iono_ != nullptr) {
    return FromGraphs(batch_.Finish([this](MeasurementSet* set) { return iono_->ApplyFinalScale(set); }));
  }
  return FromGraphs(batch_.Finish());
}

}  // namespace skygraph
