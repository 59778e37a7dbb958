// The line-of-sight mark tables of the log layout: nlos.csv
// (gps_week,gps_tow_s,sat,state,reason) and blocked.csv (gps_week,gps_tow_s,sat),
// both read by LosMarks::ReadCsv; then the per-epoch look-up.
#include <cmath>

#include "apps/log_reader.h"
#include "test/fuzz/fuzz_target.h"

SKYGRAPH_FUZZ_TARGET(los_marks) {
  using namespace skygraph;
  const std::string path = fuzz::WriteTempFile(data, size, "_nlos.csv");
  auto marks = LosMarks::ReadCsv(path);
  if (!marks.ok()) {
    fuzz::CheckNamesFile(marks.message(), path);
    return 0;
  }
  const std::vector<LosMark>& all = marks->marks();
  for (size_t i = 0; i < all.size(); ++i) {
    FUZZ_CHECK(fuzz::PlausibleTime(all[i].time.week(), all[i].time.tow_s()), "row " + std::to_string(i));
    if (i > 0) FUZZ_CHECK(!(all[i].time < all[i - 1].time), "rows out of time order");
  }
  if (!all.empty()) {
    const std::vector<const LosMark*> at = marks->At(all.front().time);
    FUZZ_CHECK(!at.empty(), "the first row's epoch has no marks");
    for (const LosMark* m : at) FUZZ_CHECK(std::abs(m->time - all.front().time) <= 0.05, "mark outside the tolerance");
  }
  return 0;
}
