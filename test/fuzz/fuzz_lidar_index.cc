// lidar/index.csv of the log layout: gps_week,gps_tow_s,file.
#include <cmath>

#include "apps/lidar_nlos.h"
#include "test/fuzz/fuzz_target.h"

SKYGRAPH_FUZZ_TARGET(lidar_index) {
  using namespace skygraph;
  const std::string path = fuzz::WriteTempFile(data, size, "_index.csv");
  auto index = ReadLidarIndex(path);
  if (!index.ok()) {
    fuzz::CheckNamesFile(index.message(), path);
    return 0;
  }
  FUZZ_CHECK(!index->empty(), "an empty index was returned");
  for (size_t i = 0; i < index->size(); ++i) {
    const LidarScanEntry& e = (*index)[i];
    FUZZ_CHECK(fuzz::PlausibleTime(e.time.week(), e.time.tow_s()), "row " + std::to_string(i) + ": " + e.time.ToString());
    FUZZ_CHECK(!e.path.empty(), "row " + std::to_string(i) + ": empty path");
    if (i > 0) FUZZ_CHECK(!(e.time < (*index)[i - 1].time), "rows out of time order");
  }
  return 0;
}
