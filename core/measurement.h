// The per-epoch measurement set: for every tracked satellite its
// observations, the satellite state at transmission time, the corrections,
// the weight, and the line-of-sight state that perception writes and every
// solver reads (docs/architecture.md, "one epoch").
#pragma once

#include <array>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/atmosphere.h"
#include "core/ephemeris.h"
#include "core/geodesy.h"
#include "core/observation.h"

namespace skygraph {

// Line-of-sight state of one satellite at one epoch.
enum class LosState : uint8_t {
  kUnknown = 0,   // nobody looked (no scan, or perception off)
  kLos,           // direct signal expected
  kNlos,          // blocked: the signal, if received, is reflected
  kNearBoundary,  // within the angular margin of a blocking object's edge
};
const char* LosStateName(LosState state);
bool ParseLosState(const std::string& text, LosState* state);

struct LineOfSight {
  LosState state = LosState::kUnknown;
  std::string reason;  // e.g. "manual", "bus 0 edge +12.3 deg", "file nlos.csv:14"
};

// Why a measurement is not used by a solver.
enum class Rejection : uint8_t {
  kNone = 0,
  kSystemDisabled,
  kNoPseudorange,
  kNoEphemeris,
  kUnhealthy,
  kEphemerisTooOld,
  kBelowHorizon,
  kElevationMask,
  kCn0Mask,
  kNlos,
  kBadValue,
  kNoSecondFrequency,  // --iono=iono_free: no code on a second band
};
const char* RejectionName(Rejection rejection);

struct Measurement {
  // Observation.
  SatId sat{GnssSystem::kGps, 1};
  std::string code;
  Band band = Band::kUnknown;
  double frequency_hz = 0.0;
  double pseudorange_m = kMissing;
  double doppler_hz = kMissing;
  double cn0_dbhz = kMissing;
  double carrier_cycles = kMissing;  // carrier phase of the tracked signal, cycles
  int lli = 0;                       // its loss-of-lock indicator (bit 0 lost lock, bit 1 half-cycle ambiguity)
  // Second frequency (dual-frequency ionosphere): code, band, carrier
  // frequency, pseudorange and C/N0; empty / kMissing without one.
  std::string code2;
  Band band2 = Band::kUnknown;
  double frequency2_hz = 0.0;
  double pseudorange2_m = kMissing;
  double cn0_2_dbhz = kMissing;
  // Slant ionospheric delay on the tracked band from the two codes (m),
  //   I = (P2 - P1 - c (T2 - T1)) / (gamma - 1),   gamma = (f1 / f2)^2,
  // with T1, T2 the group delays of the two signals; NaN without a second
  // code. P1 - c T1 - I is the ionosphere-free code combination (minus its
  // group delay). DualFrequencyIonosphere replaces it by a smoothed value.
  double iono_dual_m = kMissing;
  // Variance of iono_dual_m as a fraction of the single-epoch one: 1 for
  // the plain combination, lower after smoothing (the leverage of the fit).
  double iono_dual_noise = 1.0;
  // Variance of the smoothed iono_dual_m (m^2): the leverage times the
  // scatter of the delays about the fitted line; NaN when not smoothed.
  double iono_dual_var_m2 = kMissing;
  int iono_dual_samples = 0;  // delays in the smoothing fit
  bool iono_from_dual = false;     // UpdateGeometry: iono_m is iono_dual_m (iono_free; auto without calibration)
  double iono_klobuchar_m = 0.0;   // the broadcast model's delay on the tracked band (UpdateGeometry)
  // --iono=auto with calibration (DualFrequencyIonosphere): the broadcast
  // model scaled, iono = iono_scale K; iono_bias_m is the receiver's bias
  // between the two codes (reported, not in the delay); iono_var_m2 is the
  // variance of the delay (NaN: not calibrated).
  double iono_scale = 1.0;
  double iono_bias_m = 0.0;
  double iono_var_m2 = kMissing;
  // Satellite at transmission time (ECEF of that instant, before the Earth
  // rotation during the signal flight).
  GpsTime transmit_time;
  SatState sat_state;
  double sat_clock_m = 0.0;    // c * satellite clock bias (relativity included)
  double group_delay_m = 0.0;  // c * TGD/BGD for the tracked signal (subtracted from P)
  // Receiver-dependent terms, from the last UpdateGeometry().
  Eigen::Vector3d sat_pos_rx_frame_m = Eigen::Vector3d::Zero();  // rotated into the ECEF of reception (Sagnac)
  Eigen::Vector3d sat_vel_rx_frame_mps = Eigen::Vector3d::Zero();
  AzEl azel;
  double iono_m = 0.0;
  double tropo_m = 0.0;
  double range_m = 0.0;  // |sat_pos_rx_frame - receiver|
  // Weighting and state.
  double variance_m2 = 1.0;
  LineOfSight los;
  Rejection unavailable = Rejection::kNone;  // set when the measurement cannot be modelled
  std::string unavailable_detail;            // e.g. the ephemeris selection message

  bool Modelled() const { return unavailable == Rejection::kNone; }
  // Pseudorange corrected for everything but the receiver position and clock:
  //   P - group delay + c dts - iono - tropo = |p_sat - p_rx| + c dtr.
  double CorrectedPseudorange() const {
    return pseudorange_m - group_delay_m + sat_clock_m - iono_m - tropo_m;
  }
};

struct MeasurementSet {
  GpsTime time;  // receiver time tag (GPST)
  double receiver_clock_offset_s = 0.0;
  std::vector<Measurement> meas;
  int line = 0;  // line of the epoch in the observation file
  // Where UpdateGeometry last evaluated the atmosphere (NaN: never).
  Eigen::Vector3d atmosphere_at_ecef_m = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
};

// Ionosphere of the pseudoranges (docs/snapshot_solvers.md):
//   none       no correction;
//   klobuchar  broadcast Klobuchar (GPS coefficients, BeiDou's own for BeiDou);
//   iono_free  the dual-frequency code combination (P1 - c T1 - I with the
//              single-epoch I above); satellites without a second code are
//              rejected (no_second_frequency), as RTKLIB's dual-freq option;
//   auto       the broadcast model calibrated by the dual-frequency codes
//              (DualFrequencyIonosphere): the two codes' delays, smoothed in
//              time, scale and shift Klobuchar per clock group (a Kalman
//              filter over the log), for every satellite of the group, with
//              or without a second code; the scale only when it departs
//              significantly from 1. Without calibration: each satellite's
//              smoothed delay where it has two codes, Klobuchar for the rest.
enum class IonoModel { kNone, kKlobuchar, kIonoFree, kAuto };
const char* IonoModelName(IonoModel model);
// The weather the Saastamoinen troposphere assumes: the standard atmosphere
// of TroposphereOptions (as RTKLIB), or the UNB3m climatology of the
// receiver's latitude and the day of year (Unb3mSeaLevelWeather).
enum class TropoWeather { kStandard, kUnb3m };
const char* TropoWeatherName(TropoWeather weather);
bool ParseIonoModel(const std::string& text, IonoModel* model);
// Which satellite group delays are applied (docs/conventions.md, "Group
// delays"). Each signal's delay T is relative to the reference of the
// broadcast clock; a single-frequency user subtracts c T, the
// dual-frequency ionosphere takes the delays of both signals.
//   icd:       GPS/QZSS TGD (L1), gamma TGD (L2), TGD (L5, no ISC); Galileo
//              BGD of the message family (I/NAV: E1/E5b clock, F/NAV:
//              E1/E5a clock); BeiDou TGD1 (B1I), TGD2 (B2I), 0 (B3I, the
//              clock's reference).
//   rtklib243: as RTKLIB 2.4.3 b34 (measured with Debian's rnx2rtkp): as icd,
//              but every Galileo message is treated as I/NAV (BGD E5b/E1).
enum class GroupDelayModel { kIcd, kRtklib243 };

// Smoothing of the dual-frequency ionosphere (--iono=auto).
struct DualFrequencyIonosphereOptions {
  double window_s = 120.0;  // a line is fitted to each satellite's delays over this past span, s (0: no smoothing)
  double max_gap_s = 60.0;  // a longer gap in a satellite's delays restarts its fit, s (2 epochs of 30 s data)
  double max_jump_m = 5.0;  // a delay this far from the fit's prediction restarts it (code jump, multipath), m
  double min_span_s = 10.0; // a fit spanning less time (or of fewer than 5 delays) has no known variance, s
  // Calibrate the broadcast model to the smoothed delays (below); false:
  // each dual-frequency satellite's smoothed delay as it is, Klobuchar for the others.
  bool calibrate = true;
  double scale_sigma = 0.5;            // prior of the model's scale: 1 +- this (Klobuchar removes about half)
  double scale_psd_per_s = 1e-5;       // random walk of the scale, 1/s (0.19 in an hour)
  double bias_psd_m2ps = 1e-4;         // random walk of the receiver's inter-frequency bias, m^2/s
  double min_elevation_deg = 20.0;     // satellites below this do not calibrate (multipath of both codes), deg
  // Each satellite's own constant error of its dual-frequency delay (the
  // code biases that no broadcast group delay removes, e.g. GPS P1-C1 where
  // C1 stands for P1, and the slow multipath of two codes): a state of the
  // filter per satellite, 0 +- this, m on the tracked band. 0: none (every
  // epoch's delay counts as independent of the last ones').
  double sat_bias_sigma_m = 0.3;
  // The spread of the scale that one scale cannot tell from the broadcast
  // model's own error of shape (its map of the vertical delay, its day
  // curve) and from the slow errors of two codes: the scale is used only
  // when it departs from 1 by kScaleSignificance sqrt(var + this^2).
  double scale_model_sigma = 0.2;
  // fgo: the batch applies the scale used at the end of the log to every
  // epoch before it solves (DualFrequencyIonosphere::ApplyFinalScale); the
  // real-time modes cannot.
  bool fgo_final_scale = true;
  std::string Validate() const;
};

struct MeasurementOptions {
  std::array<bool, kNumSystems> systems{true, true, true, true, true, false, false};  // G R E C J S I
  EphemerisSelectionOptions ephemeris;
  IonoModel iono = IonoModel::kAuto;
  bool beidou_klobuchar = true;  // BeiDou satellites use the BDS coefficients when the nav file has them
  bool troposphere = true;       // Saastamoinen
  TroposphereOptions tropo;     // the weather with TropoWeather::kStandard
  TropoWeather tropo_weather = TropoWeather::kStandard;
  GroupDelayModel group_delay = GroupDelayModel::kIcd;
  DualFrequencyIonosphereOptions dual_iono;  // --iono=auto
  std::string Validate() const;
};

// Observations + ephemerides -> measurements with satellite states. Satellites
// that cannot be modelled stay in the set with `unavailable` set, so that
// nothing is dropped without a reason.
MeasurementSet BuildMeasurementSet(const ObsEpoch& epoch, const NavData& nav, const MeasurementOptions& options);

// Recomputes the receiver-dependent terms (Sagnac-rotated satellite position,
// range, azimuth/elevation, ionosphere, troposphere) at receiver_ecef. A
// receiver far from the Earth's surface (|height| > 100 km, e.g. the
// origin during the first iteration) gets no atmosphere corrections. The
// atmosphere is kept when the receiver moved less than
// kAtmosphereReuseDistance_m since it was last evaluated (the last
// Gauss-Newton iterations): the zenith troposphere changes by 0.3 mm per
// metre of height, so 1 cm costs at most 3 um at zenith, 30 um at 5 deg.
inline constexpr double kAtmosphereReuseDistance_m = 0.01;
void UpdateGeometry(const Eigen::Vector3d& receiver_ecef, const NavData& nav, const MeasurementOptions& options,
                    MeasurementSet* set);

// Clock group of a system: QZSS shares the GPS clock (same time scale),
// every other constellation has its own receiver clock state.
int ClockGroup(GnssSystem system);
inline constexpr int kNumClockGroups = 6;  // GPS(+QZSS), GLONASS, Galileo, BeiDou, SBAS, IRNSS
const char* ClockGroupName(int group);

// The dual-frequency ionosphere of --iono=auto.
//
// Smoothing: for each satellite, a straight line fitted by least squares to
// its delays iono_dual_m of the last window_s seconds, evaluated at the
// epoch (causal). The slant delay changes smoothly (a few cm a minute), the
// code noise of the single-epoch delay (about 2.2 sigma of the L1 code for
// GPS L1/L2) does not, so the fit keeps the delay and removes most of the
// noise. iono_dual_noise becomes the fit's leverage at the epoch (its
// variance over the single-epoch one), iono_dual_var_m2 the leverage times
// the scatter of the delays about the line (known once the fit spans
// min_span_s and 5 delays). A gap longer than max_gap_s, a change of the
// second code, or a delay more than max_jump_m from the fit restart the
// satellite.
//
// Calibration (options.calibrate): the smoothed delays of a clock group
// are, with K_s the broadcast model's delay at the receiver,
//   I_s = alpha K_s + b + e_s
// alpha (the model's scale, prior 1 +- scale_sigma, a slow random walk) and
// b (the receiver's inter-frequency bias between the two codes, common to
// the group, a slow random walk) are a Kalman filter over the log; each
// epoch's smoothed delay counts with its variance times the number of
// epochs in its fit (the fits of consecutive epochs share their data), and
// only satellites above min_elevation_deg count (multipath of two codes).
// Every satellite of the group, with or without a second code, gets
// alpha_used K: alpha_used is 1 while alpha is within kScaleSignificance - 1
// standard deviations of 1 (the filter's variance plus
// scale_model_sigma^2), alpha beyond kScaleSignificance + 1, and in between
// in proportion, so that the correction does not step. b is between the
// two codes, not in the tracked code's delay: it is reported
// (iono_bias_m, conditioned on alpha_used), not applied. iono_var_m2 is the
// variance of the delay.
//
// With sat_bias_sigma_m > 0 the model is I_s = alpha K_s + b + c_s + e_s:
// each satellite's constant error c_s (0 +- sat_bias_sigma_m, kept while the
// satellite's fit goes on, dropped when it restarts after a gap or a change
// of code) is a state of the filter too. A satellite then tells the scale
// only through the change of K_s along its pass and the spread of K_s over
// many satellites, not by repeating its bias every epoch, so a few
// satellites' code biases no longer make a scale "significant".
inline constexpr double kScaleSignificance = 3.0;
class DualFrequencyIonosphere {
 public:
  explicit DualFrequencyIonosphere(const DualFrequencyIonosphereOptions& options = {});
  // Smooths iono_dual_m of every measurement of the epoch that has one; with
  // calibration, sets iono_scale, iono_bias_m and iono_var_m2 of every
  // measurement, the broadcast model evaluated at approx_ecef (the last
  // solution: the model varies over kilometres).
  void Apply(MeasurementSet* set, const NavData& nav = NavData(), const MeasurementOptions& options = {},
             const Eigen::Vector3d& approx_ecef = Eigen::Vector3d::Zero());
  int restarts() const { return restarts_; }  // fits restarted after a jump (not counting gaps or new satellites)
  // The calibration of a clock group: scale, bias (m) and their standard deviations.
  struct Calibration {
    bool active = false;
    double scale = 1.0, bias_m = 0.0;
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    GpsTime time;
    // With sat_bias_sigma_m > 0: the filter's state (scale, bias, then one
    // bias per satellite of sats, m) and its covariance.
    std::vector<int> sats;         // SatId::Index() of each satellite state
    std::vector<int> generations;  // the satellite's Track::generation when its state was made
    Eigen::VectorXd x;
    Eigen::MatrixXd p;
  };
  const Calibration& calibration(int clock_group) const { return calibration_[clock_group]; }
  // The scale the calibration of a clock group gives its satellites now
  // (1 when inactive; the gradual use of the filter's scale, above).
  double UsedScale(int clock_group) const;
  // A batch solver's second look (fgo, --iono_fgo_final_scale): every
  // measurement of *set that the calibration reached (iono_var_m2 finite)
  // gets the scale used at the end of the log, the estimate from all of it,
  // and the set's atmosphere is recomputed at its next UpdateGeometry.
  // Returns whether a scale changed.
  bool ApplyFinalScale(MeasurementSet* set) const;

 private:
  struct Sample {
    GpsTime time;
    double iono_m;
  };
  struct Track {
    std::string code2;
    std::vector<Sample> samples;  // oldest first, within window_s of the last
    GpsTime last_time;            // of the last delay
    int generation = 0;           // counts the restarts after a gap or a change of code
  };
  void Calibrate(MeasurementSet* set, const NavData& nav, const MeasurementOptions& options,
                 const Eigen::Vector3d& approx_ecef);
  // The update of Calibrate with a state per satellite (sat_bias_sigma_m > 0);
  // false when it did not give a finite state.
  bool UpdateWithSatelliteBiases(const MeasurementSet& set, const std::vector<double>& k,
                                 const std::vector<bool>& usable, int group, Calibration* c) const;
  DualFrequencyIonosphereOptions options_;
  std::array<Track, kMaxSatIndex> tracks_;
  std::array<Calibration, kNumClockGroups> calibration_;
  int restarts_ = 0;
};


}  // namespace skygraph
