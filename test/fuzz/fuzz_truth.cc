// truth.csv of the log layout (gps_week,gps_tow_s,lat_deg,lon_deg,height_m;
// GraphGNSSLib's groundTruth files read alike), then interpolation.
#include <cmath>

#include "core/solution_io.h"
#include "test/fuzz/fuzz_target.h"

SKYGRAPH_FUZZ_TARGET(truth) {
  using namespace skygraph;
  const std::string path = fuzz::WriteTempFile(data, size, "_truth.csv");
  auto truth = Truth::ReadCsv(path);
  if (!truth.ok()) {
    fuzz::CheckNamesFile(truth.message(), path);
    return 0;
  }
  FUZZ_CHECK(truth->size() > 0, "empty truth returned");
  const GpsTime begin = truth->begin_time(), end = truth->end_time();
  FUZZ_CHECK(fuzz::PlausibleTime(begin.week(), begin.tow_s()) && fuzz::PlausibleTime(end.week(), end.tow_s()),
             begin.ToString() + " .. " + end.ToString());
  for (const GpsTime t : {begin, begin + 0.5, begin + (end - begin) / 2, end, end + 0.01}) {
    Eigen::Vector3d p;
    if (truth->At(t, &p)) FUZZ_CHECK(p.allFinite(), "truth at " + t.ToString() + " not finite");
  }
  return 0;
}
