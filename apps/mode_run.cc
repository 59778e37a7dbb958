#include "apps/mode_run.h"

#include <chrono>

#include "core/geodesy.h"

namespace skygraph {
namespace {

using Clock = std::chrono::steady_clock;
double SecondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The .pos header: the program, the mode, the input files, the settings.
std::vector<std::string> PosHeader(const std::string& mode, const SolveConfig& config) {
  std::vector<std::string> header = {"program   : skygraph_solve", "mode      : " + mode,
                                     "obs file  : " + config.obs_path};
  for (const std::string& n : config.nav_paths) header.push_back("nav file  : " + n);
  for (const std::string& s : config.settings) header.push_back("setting   : " + s);
  return header;
}

}  // namespace

ModeRun::ModeRun(std::string name, std::unique_ptr<SolveMode> mode, const SolveConfig& config)
    : name_(std::move(name)), mode_(std::move(mode)), truth_(config.truth), truth_max_gap_s_(config.truth_max_gap_s) {}

Result<std::unique_ptr<ModeRun>> ModeRun::Open(const std::string& name, const SolveConfig& config, const NavData& nav,
                                               const Eigen::Vector3d& start_ecef_m) {
  std::unique_ptr<ModeRun> run(new ModeRun(name, MakeSolveMode(name, config, nav, start_ecef_m), config));
  if (config.out_dir.empty()) return run;
  const OutputTarget target{config.out_dir, name, run->mode_->has_dynamics(), config.pos_format,
                            PosHeader(name, config)};
  for (const std::string& format : config.formats) {
    auto output = FindOutputFormat(format)->open(target);
    if (!output.ok()) return output.status();
    run->outputs_.push_back(std::move(output.value()));
  }
  return run;
}

void ModeRun::AddEpoch(MeasurementSet* set) {
  const auto start = Clock::now();
  const std::vector<ModeEpoch> out = mode_->AddEpoch(set);
  stats_.AddTime(SecondsSince(start));
  Record(out);
}

Result<ModeSummary> ModeRun::Finish() {
  const auto start = Clock::now();
  const std::vector<ModeEpoch> out = mode_->Finish();
  stats_.AddTime(SecondsSince(start));
  Record(out);
  for (auto& output : outputs_) {
    const Status st = output->Close();
    if (!st.ok()) return st;
  }
  ModeSummary summary = stats_.Summary(name_);
  summary.tdcp = mode_->tdcp_stats();
  summary.prior_resets = mode_->prior_resets();
  return summary;
}

void ModeRun::Record(const std::vector<ModeEpoch>& epochs) {
  for (const ModeEpoch& epoch : epochs) {
    const EpochSolution& s = epoch.solution;
    Eigen::Vector3d truth_ecef_m;
    const bool has_truth = truth_ && truth_->At(s.solution_time, &truth_ecef_m, truth_max_gap_s_);
    std::optional<TruthError> error;
    if (has_truth && s.usable) {
      const Eigen::Vector3d d = EcefToEnu(s.pos_ecef_m, truth_ecef_m);
      error = TruthError{d.norm(), d.head<2>().norm(), d.z(), d.x(), d.y()};
    }
    stats_.Add(s.usable, has_truth, error);
    for (auto& output : outputs_) output->Write(epoch, error);
  }
}

Result<std::vector<std::unique_ptr<ModeRun>>> OpenModeRuns(const SolveConfig& config, const NavData& nav,
                                                           const Eigen::Vector3d& start_ecef_m) {
  std::vector<std::unique_ptr<ModeRun>> runs;
  for (const std::string& name : config.modes) {
    auto run = ModeRun::Open(name, config, nav, start_ecef_m);
    if (!run.ok()) return run.status();
    runs.push_back(std::move(run.value()));
  }
  return runs;
}

}  // namespace skygraph
