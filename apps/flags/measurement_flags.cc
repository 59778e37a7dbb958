#include "apps/flags/measurement_flags.h"

#include "core/file_util.h"

namespace skygraph::flags {
namespace {

std::string Systems(const MeasurementOptions& o) {
  std::string out;
  for (int i = 0; i < kNumSystems; ++i) {
    if (!o.systems[i]) continue;
    if (!out.empty()) out += ',';
    out += SystemLetter(static_cast<GnssSystem>(i));
  }
  return out;
}

Status SetSystems(const std::string& text, MeasurementOptions* o) {
  o->systems.fill(false);
  for (const std::string& s : SplitList(text, ',')) {
    const auto sys = s.size() == 1 ? SystemFromLetter(s[0]) : std::nullopt;
    if (!sys || s[0] == ' ') return Status::Error("unknown system '" + s + "' (G R E C J)");
    o->systems[static_cast<int>(*sys)] = true;
  }
  return Status::Ok();
}

// A bool field spelled as two words.
FlagSpec<MeasurementOptions> Switch(const char* name, const char* help, bool MeasurementOptions::*field,
                                    const std::string& yes, const std::string& no) {
  return Custom<MeasurementOptions, std::string>(
      name, help, [=](const MeasurementOptions& o) { return o.*field ? yes : no; },
      [=](const std::string& text, MeasurementOptions* o) {
        if (text != yes && text != no) return Status::Error("expected " + yes + " or " + no);
        o->*field = text == yes;
        return Status::Ok();
      });
}

}  // namespace

const FlagGroup<MeasurementOptions>& MeasurementFlags() {
  using M = MeasurementOptions;
  static const FlagGroup<M> group(
      "measurement", "measurement model (core/measurement.h MeasurementOptions)",
      {
          Custom<M, std::string>("systems", "satellite systems to use: G R E C J", Systems, SetSystems),
          Choice("iono",
                 "ionosphere: klobuchar, none, iono_free (dual-frequency code combination; satellites without a "
                 "second code are left out) or auto (the dual-frequency delays, smoothed over --iono_smoothing_s, "
                 "calibrate the broadcast model for every satellite; docs/snapshot_solvers.md)",
                 IonoModelName, {IonoModel::kKlobuchar, IonoModel::kNone, IonoModel::kIonoFree, IonoModel::kAuto},
                 &M::iono),
          Field("iono_smoothing_s",
                "--iono=auto: span of the line fitted to each satellite's dual-frequency delay, s (0: none)",
                &M::dual_iono, &DualFrequencyIonosphereOptions::window_s),
          Field("iono_min_span_s",
                "--iono=auto: time a satellite's fit must span (and 5 delays) before it calibrates the broadcast "
                "model, s",
                &M::dual_iono, &DualFrequencyIonosphereOptions::min_span_s),
          Field("iono_sat_bias_m",
                "--iono=auto: each satellite's own constant error of its dual-frequency delay (code biases no "
                "group delay removes), a state of the calibration per satellite, 0 +- this, m (0: none)",
                &M::dual_iono, &DualFrequencyIonosphereOptions::sat_bias_sigma_m),
          Field("iono_scale_model_sigma",
                "--iono=auto: spread of the broadcast model's scale that is its own error of shape, not a scale; "
                "the calibrated scale is used from 2 to 4 sqrt(var + this^2) away from 1, gradually",
                &M::dual_iono, &DualFrequencyIonosphereOptions::scale_model_sigma),
          Field("iono_fgo_final_scale",
                "--iono=auto, fgo: every epoch of the batch gets the calibration's scale of the log's end "
                "(the estimate from all of it) before the batch is solved",
                &M::dual_iono, &DualFrequencyIonosphereOptions::fgo_final_scale),
          Field("iono_calibrate",
                "--iono=auto: scale the broadcast model to the dual-frequency delays (false: each satellite's own "
                "smoothed delay, Klobuchar for the rest)",
                &M::dual_iono, &DualFrequencyIonosphereOptions::calibrate),
          Switch("beidou_iono", "Klobuchar coefficients for BeiDou: bds (its own when the nav file has them) or gps",
                 &M::beidou_klobuchar, "bds", "gps"),
          Switch("tropo", "troposphere model: saastamoinen or none", &M::troposphere, "saastamoinen", "none"),
          Choice("tropo_weather",
                 "weather of the troposphere model: standard (15 C, 1013.25 hPa, 70 % at sea level, as RTKLIB) or "
                 "unb3m (the UNB3m climatology of the latitude and day of year); docs/snapshot_solvers.md",
                 TropoWeatherName, {TropoWeather::kStandard, TropoWeather::kUnb3m}, &M::tropo_weather),
          Choice("group_delay",
                 "satellite group delays: icd, or rtklib243 (as RTKLIB 2.4.3: Galileo BGD E5a/E1 for every message)",
                 std::vector<std::pair<std::string, GroupDelayModel>>{{"icd", GroupDelayModel::kIcd},
                                                                      {"rtklib243", GroupDelayModel::kRtklib243}},
                 &M::group_delay),
      });
  return group;
}

Result<MeasurementOptions> MeasurementOptionsFromFlags() { return OptionsFromFlags(MeasurementFlags()); }

}  // namespace skygraph::flags
