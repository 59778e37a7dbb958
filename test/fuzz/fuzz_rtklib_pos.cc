// RTKLIB .pos solution reader (xyz or llh, week/tow or calendar time).
#include <cmath>

#include "core/solution_io.h"
#include "test/fuzz/fuzz_target.h"

SKYGRAPH_FUZZ_TARGET(rtklib_pos) {
  using namespace skygraph;
  const std::string path = fuzz::WriteTempFile(data, size, ".pos");
  auto records = ReadRtklibPos(path);
  if (!records.ok()) {
    fuzz::CheckNamesFile(records.message(), path);
    return 0;
  }
  for (const PosRecord& r : records.value()) {
    FUZZ_CHECK(fuzz::PlausibleTime(r.time.week(), r.time.tow_s()) && r.pos_ecef_m.allFinite(),
               "record at " + r.time.ToString());
  }
  return 0;
}
