// RINEX navigation reader (2.x GPS/GLONASS/mixed, 3.x, 4.00): every record,
// then the orbit and clock of every stored ephemeris at its reference time
// and an hour later (what BuildMeasurementSet asks of NavData).
#include <cmath>

#include "core/rinex_nav.h"
#include "test/fuzz/fuzz_target.h"

namespace {

void CheckState(const skygraph::NavData& nav, skygraph::SatId sat, skygraph::GpsTime t) {
  const skygraph::EphemerisSelectionOptions options;
  auto state = nav.ComputeState(sat, t, options);
  if (!state.ok()) return;
  FUZZ_CHECK(state->pos_ecef_m.allFinite() && state->vel_ecef_mps.allFinite() && std::isfinite(state->clock_bias_s) &&
                 std::isfinite(state->clock_drift_sps),
             sat.ToString() + " at " + t.ToString() + ": a state with a non-finite value was returned as valid");
}

}  // namespace

SKYGRAPH_FUZZ_TARGET(rinex_nav) {
  using namespace skygraph;
  const std::string path = fuzz::WriteTempFile(data, size, ".nav");
  NavData nav;
  RinexNavStats stats;
  const Status st = ReadRinexNav(path, &nav, &stats);
  FUZZ_CHECK(stats.messages.size() <= RinexNavStats::kMaxMessages, std::to_string(stats.messages.size()));
  for (const std::string& m : stats.messages) fuzz::CheckNamesFileLine(m, path);
  if (!st.ok()) {
    fuzz::CheckNamesFile(st.message(), path);
    return 0;
  }
  for (int system = 0; system < kNumSystems; ++system) {
    for (int prn = 1; prn <= 63; ++prn) {
      const SatId sat(static_cast<GnssSystem>(system), prn);
      for (const KeplerEphemeris& eph : nav.kepler(sat)) {
        CheckState(nav, sat, eph.toe);
        CheckState(nav, sat, eph.toe + 3600.0);
      }
      for (const GlonassEphemeris& eph : nav.glonass(sat)) {
        CheckState(nav, sat, eph.toe);
        CheckState(nav, sat, eph.toe + 900.0);
      }
    }
  }
  return 0;
}
