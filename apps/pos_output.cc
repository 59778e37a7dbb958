// <mode>.pos: RTKLIB's solution format (core/solution_io.h PosWriter), one
// line per usable epoch, tagged with the clock-corrected time like RTKLIB.
#include "apps/solution_output.h"

namespace skygraph {
namespace {

class PosOutput : public SolutionOutput {
 public:
  explicit PosOutput(std::unique_ptr<PosWriter> writer) : writer_(std::move(writer)) {}
  void Write(const ModeEpoch& epoch, const std::optional<TruthError>&) override {
    const EpochSolution& s = epoch.solution;
    if (!s.usable) return;
    PosRecord rec;
    rec.time = s.solution_time;
    rec.pos_ecef_m = s.pos_ecef_m;
    rec.num_sats = s.num_used;
    rec.cov_ecef_m2 = s.cov_ecef_m2;
    writer_->Write(rec);
  }
  Status Close() override { return writer_->Close(); }

 private:
  std::unique_ptr<PosWriter> writer_;
};

}  // namespace

Result<std::unique_ptr<SolutionOutput>> OpenPosOutput(const OutputTarget& target) {
  auto writer = PosWriter::Open(target.dir + "/" + target.mode + ".pos", target.pos_format, target.header);
  if (!writer.ok()) return writer.status();
  return std::unique_ptr<SolutionOutput>(std::make_unique<PosOutput>(std::move(writer.value())));
}

}  // namespace skygraph
