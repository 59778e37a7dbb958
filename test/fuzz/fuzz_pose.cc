// pose.csv of the log layout: gps_week,gps_tow_s,roll_deg,pitch_deg,heading_deg.
#include <cmath>

#include "apps/lidar_nlos.h"
#include "test/fuzz/fuzz_target.h"

SKYGRAPH_FUZZ_TARGET(pose) {
  using namespace skygraph;
  const std::string path = fuzz::WriteTempFile(data, size, "_pose.csv");
  auto rows = ReadPoseCsv(path);
  if (!rows.ok()) {
    fuzz::CheckNamesFile(rows.message(), path);
    return 0;
  }
  for (size_t i = 0; i < rows->size(); ++i) {
    const PoseRow& r = (*rows)[i];
    FUZZ_CHECK(fuzz::PlausibleTime(r.time.week(), r.time.tow_s()) && std::isfinite(r.attitude.roll_rad) &&
                   std::isfinite(r.attitude.pitch_rad) && std::isfinite(r.attitude.heading_rad),
               "row " + std::to_string(i) + " not finite");
    if (i > 0) FUZZ_CHECK(!(r.time < (*rows)[i - 1].time), "rows out of time order");
  }
  return 0;
}
