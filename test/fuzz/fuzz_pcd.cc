// PCD v0.7 scan reader: DATA ascii, binary and binary_compressed (LZF), any
// field layout (x y z, intensity, ring, time; float32/float64 and others).
#include <cmath>

#include "perception/scan_io.h"
#include "test/fuzz/fuzz_target.h"

SKYGRAPH_FUZZ_TARGET(pcd) {
  using namespace skygraph;
  const std::string path = fuzz::WriteTempFile(data, size, ".pcd");
  auto scan = perception::ReadScan(path);
  if (!scan.ok()) {
    fuzz::CheckNamesFile(scan.message(), path);
    return 0;
  }
  const perception::Scan& s = scan.value();
  FUZZ_CHECK(!s.points.empty(), "a scan without points was returned");
  for (const auto& p : s.points) FUZZ_CHECK(p.allFinite(), "non-finite point returned");
  FUZZ_CHECK(s.intensity.empty() || s.intensity.size() == s.points.size(), "intensity size");
  FUZZ_CHECK(s.ring.empty() || s.ring.size() == s.points.size(), "ring size");
  FUZZ_CHECK(s.time_s.empty() || s.time_s.size() == s.points.size(), "time size");
  for (const float t : s.time_s) FUZZ_CHECK(std::isfinite(t), "non-finite point time returned");
  return 0;
}
