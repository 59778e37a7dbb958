// SP3-a/c/d precise orbit reader, then interpolation at the samples and between them.
#include <cmath>

#include "core/sp3.h"
#include "test/fuzz/fuzz_target.h"

SKYGRAPH_FUZZ_TARGET(sp3) {
  using namespace skygraph;
  const std::string path = fuzz::WriteTempFile(data, size, ".sp3");
  PreciseOrbit orbit;
  const Status st = orbit.ReadSp3(path);
  if (!st.ok()) {
    fuzz::CheckNamesFile(st.message(), path);
    FUZZ_CHECK(orbit.Satellites().empty(), "a failed read kept satellites");
    return 0;
  }
  for (const SatId sat : orbit.Satellites()) {
    const std::vector<PreciseRecord>& samples = orbit.OrbitSamples(sat);
    for (size_t i = 0; i < samples.size() && i < 4; ++i) {
      FUZZ_CHECK(samples[i].pos_ecef_m.allFinite(), sat.ToString() + " sample not finite");
      for (const double offset_s : {0.0, 0.5, 450.0}) {
        const GpsTime t = samples[i].time + offset_s;
        Eigen::Vector3d p;
        if (orbit.Position(sat, t, &p)) FUZZ_CHECK(p.allFinite(), sat.ToString() + " position at " + t.ToString());
        double clock_s = 0.0;
        if (orbit.ClockBias(sat, t, &clock_s)) FUZZ_CHECK(std::isfinite(clock_s), sat.ToString() + " clock");
      }
    }
  }
  return 0;
}
