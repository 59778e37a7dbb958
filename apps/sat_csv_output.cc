// <mode>_sats.csv: one row per satellite and epoch (columns in
// docs/skygraph_solve.md): selection, line-of-sight state, geometry, residual.
#include "apps/solution_output.h"
#include "core/file_util.h"

namespace skygraph {
namespace {

class SatCsvOutput : public SolutionOutput {
 public:
  explicit SatCsvOutput(std::unique_ptr<OutputFile> file) : file_(std::move(file)) {}
  void Write(const ModeEpoch& epoch, const std::optional<TruthError>&) override {
    const EpochSolution& s = epoch.solution;
    for (const SatReport& r : s.sats) {
      std::fprintf(file_->get(), "%d,%.3f,%s,%d,%s,%s,%.3f,%.3f,%.1f,%.4f,%.4f,%.4f,%.4f\n", s.time.week(),
                   s.time.tow_s(), r.sat.ToString().c_str(), r.used ? 1 : 0,
                   r.used ? "" : (r.rejection == Rejection::kNone ? "not_solved" : RejectionName(r.rejection)),
                   LosStateName(r.los), r.elevation_deg, r.azimuth_deg, r.cn0_dbhz, r.residual_m, r.sigma_m, r.iono_m,
                   r.tropo_m);
    }
  }
  Status Close() override { return file_->Close(); }

 private:
  std::unique_ptr<OutputFile> file_;
};

}  // namespace

Result<std::unique_ptr<SolutionOutput>> OpenSatCsvOutput(const OutputTarget& target) {
  auto file = OutputFile::Open(target.dir + "/" + target.mode + "_sats.csv");
  if (!file.ok()) return file.status();
  std::fputs("gps_week,gps_tow_s,sat,used,rejection,los,elevation_deg,azimuth_deg,cn0_dbhz,residual_m,"
             "sigma_m,iono_m,tropo_m\n",
             file.value()->get());
  return std::unique_ptr<SolutionOutput>(std::make_unique<SatCsvOutput>(std::move(file.value())));
}

}  // namespace skygraph
