#include "apps/listed_marks.h"

namespace skygraph {

Result<ListedMarks> ListedMarks::Open(const SolveConfig& config) {
  ListedMarks marks;
  marks.exclude_sats_ = config.exclude_sats;
  marks.time_tolerance_s_ = config.nlos_time_tolerance_s;
  if (!config.nlos_file.empty()) {
    auto file = LosMarks::ReadCsv(config.nlos_file);
    if (!file.ok()) return file.status();
    marks.file_ = std::move(file.value());
  }
  return marks;
}

void ListedMarks::Apply(MeasurementSet* set) {
  for (Measurement& m : set->meas) {
    for (const SatId& s : exclude_sats_) {
      if (s != m.sat) continue;
      m.los.state = LosState::kNlos;
      m.los.reason = "manual";
      ++applied_;
    }
  }
  if (!file_) return;
  for (const LosMark* mark : file_->At(set->time, time_tolerance_s_)) {
    bool matched = false;
    for (Measurement& m : set->meas) {
      if (m.sat != mark->sat) continue;
      matched = true;
      m.los.state = mark->state;
      m.los.reason = mark->reason;
      if (mark->state == LosState::kNlos) ++applied_;
    }
    if (!matched) ++unmatched_;
  }
}

}  // namespace skygraph
