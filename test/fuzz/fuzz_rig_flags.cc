// rig.flags of the log layout (gflags flag file; unknown flags ignored).
#include <cmath>

#include "apps/lidar_nlos.h"
#include "test/fuzz/fuzz_target.h"

SKYGRAPH_FUZZ_TARGET(rig_flags) {
  using namespace skygraph;
  const std::string path = fuzz::WriteTempFile(data, size, "_rig.flags");
  auto rig = ReadRigFlags(path);
  if (!rig.ok()) {
    fuzz::CheckNamesFile(rig.message(), path);
    return 0;
  }
  if (rig->antenna_in_lidar_m) FUZZ_CHECK(rig->antenna_in_lidar_m->allFinite(), "antenna offset not finite");
  if (rig->static_heading_deg) FUZZ_CHECK(std::isfinite(*rig->static_heading_deg), "heading not finite");
  return 0;
}
