// Steps 8 and 9: a bus in the skyplot of the antenna and the line-of-sight
// decision per satellite (paper section IV.A, Algorithm 2, Table I).
//
// Everything is in the antenna-centred ENU frame (rig.h): azimuth clockwise
// from north, elevation above the antenna's horizon, heights from the antenna.
//
// Methods (docs/perception.md gives the full reading):
//   paper      Algorithm 2. For each bus: its azimuth span between the two edge
//              beams (the extreme azimuths of the box) and its top edge
//              el_edge(az) (the highest blocked elevation at each azimuth: the
//              whole edge, not its two end points). A satellite
//                - outside every span, or above the edge: LOS;
//                - inside a span within theta_thres of an edge beam: near boundary (kept);
//                - inside a span and below the edge with
//                  S = 1/2 * span_deg * (el_edge - el_sat)_deg  >  S_threshold [deg^2]: NLOS,
//                  unless its C/N0 >= SNR_threshold (kept as LOS: a strong signal is direct);
//                - below the edge with S <= S_threshold: near boundary (kept).
//   geometric  the exact test: the ray from the antenna towards the satellite
//              enters an extended bus box -> NLOS, else LOS; but when one of the
//              rays margin_deg away (8 directions) disagrees with the central
//              ray, the satellite is within the margin of an edge -> near boundary.
//              With geometric_snr (Algorithm 2's last rule, Table I's
//              SNR_threshold): a satellite whose ray enters a box but whose
//              C/N0 >= SNR_threshold is kept as LOS (a strong signal is direct).
#pragma once

#include <string>
#include <vector>

#include "core/geodesy.h"
#include "core/measurement.h"
#include "core/sat_id.h"
#include "perception/rig.h"

namespace skygraph::perception {

// Highest elevation at azimuth az_rad whose ray hits the box (bisection to
// 1e-5 rad); false when no ray at that azimuth hits it.
bool EdgeElevation(const Box3& box_enu, double az_rad, double* el_rad);

struct SkyplotEdge {
  double az_min_rad = 0.0;        // first edge beam, [0, 2 pi)
  double span_rad = 0.0;          // clockwise from az_min to the second edge beam; 2 pi when the antenna is under the box
  std::vector<AzEl> top;          // the top edge, az_min to az_min + span, in steps
  bool Contains(double az_rad) const;
  // Azimuth distance to the nearer edge beam (>= 0), radians.
  double DistanceToBeam(double az_rad) const;
};
SkyplotEdge ProjectTopEdge(const Box3& box_enu, double step_rad);

enum class NlosMethod { kPaper, kGeometric };
const char* NlosMethodName(NlosMethod method);
bool ParseNlosMethod(const std::string& text, NlosMethod* method);

struct PaperNlosOptions {          // Table I
  double area_threshold_deg2 = 10.0;  // S_threshold, deg^2 of the (azimuth, elevation) plane
  double snr_threshold_dbhz = 45.0;   // SNR_threshold, dB-Hz
  double theta_threshold_deg = 5.0;   // theta_thres, degrees of azimuth from an edge beam
};

// Satellites behind a possible bus only (bus_classifier.h: a face a truck
// could show as well) are NLOS when the box blocks the ray (the geometric
// test, either method) and the signal is weak for its elevation: its C/N0
// at least drop_db below the direct signal's expected there, the given
// quantile of every C/N0 the receiver has reported so far in that
// elevation band (Cn0Profile), the band widened by its neighbours up to
// spread_deg either side until it holds min_samples. With fewer, nothing is
// marked. The drop is at least drop_db and at least drop_sigmas standard
// deviations of the band's C/N0 spread, estimated from its upper part,
// (q0.9 - q0.75) / 0.607 (a normal's sigma): a receiver whose direct
// signals fade by several dB cannot tell a reflection by its C/N0, and the
// rule then marks nothing it cannot tell.
// The pseudorange is the signal's second piece of evidence (the caller
// computes it, apps/lidar_nlos.h): a satellite the C/N0 marks is NLOS only
// when its residual against the fix of the other satellites
// (core/consistency.h) is at least min_excess_m. A reflected signal arrives
// late by its extra path; a direct one that fades (a car's patch antenna,
// a van's roof the box was extended over) does not. Where the residual
// cannot be had (too few other satellites), the C/N0 decides alone.
struct PossibleBusOptions {
  double drop_db = 6.0;       // dB below the expected direct C/N0, at least
  double drop_sigmas = 0.0;   // ... and at least this many sigmas of the band's spread (0: drop_db only)
  double quantile = 0.9;      // of the C/N0 seen in the elevation band
  int min_samples = 30;       // in the (widened) band before it is trusted
  double band_deg = 5.0;      // elevation band width, degrees
  double spread_deg = 15.0;   // the band is widened at most this far either side, degrees
  bool pseudorange_check = true;  // ... and the residual at least min_excess_m (where it can be had)
  double min_excess_m = 4.0;      // metres
  // A satellite the box blocks whose C/N0 is not weak is NLOS all the same
  // when its residual against the fix without every satellite the possible
  // buses block (core/consistency.h, the suspects) is at least this, metres
  // (0: off; with pseudorange_check only).
  double strong_min_excess_m = 0.0;
};

struct LosOptions {
  NlosMethod method = NlosMethod::kGeometric;
  PaperNlosOptions paper;
  PossibleBusOptions possible;
  double margin_deg = 0.5;      // geometric: angular margin of the near-boundary state, degrees
  bool geometric_snr = true;    // geometric: C/N0 >= paper.snr_threshold_dbhz behind a box is kept as LOS
  // Near the boundary of a bus (either method), the signal decides: NLOS
  // when the C/N0 is weak by the possible buses' rule (and, where the caller
  // tests it, the pseudorange late); else near boundary, as without it.
  bool near_boundary_by_signal = false;
  double edge_step_deg = 0.5;   // skyplot top-edge sampling step, degrees
  std::string Validate() const;
};

struct SatDirection {
  SatId sat{GnssSystem::kGps, 1};
  AzEl azel;                 // from the antenna, radians
  double cn0_dbhz = kMissing;
};

// The C/N0 of a direct signal at each elevation, learned from the log:
// every C/N0 the receiver reports goes into a histogram of its elevation
// band (0.25 dB-Hz bins, 0-64 dB-Hz); the expected direct C/N0 is an upper
// quantile of the band (most signals are direct, the reflected ones are
// weaker). Causal: only what was added so far counts.
class Cn0Profile {
 public:
  explicit Cn0Profile(double band_deg = 5.0);
  void Add(double elevation_rad, double cn0_dbhz);  // ignores missing and non-finite values
  // The quantile of the band of elevation_rad and of its neighbours up to
  // spread_rad either side, as many as it takes to hold min_samples (the
  // nearest first); false when even the widest holds fewer.
  // spread_db (may be null): the band's spread as a normal's sigma,
  // (q0.9 - q0.75) / 0.607 of the same widened band.
  bool Expected(double elevation_rad, double quantile, int min_samples, double* cn0_dbhz,
                double spread_rad = 0.0, double* spread_db = nullptr) const;
  int Samples(double elevation_rad) const;

 private:
  int Band(double elevation_rad) const;
  // The quantile of bands lo..hi (holding n values), dB-Hz.
  double Quantile(int lo, int hi, int n, double quantile) const;
  static constexpr int kBins = 256;  // 0.25 dB-Hz
  double band_rad_;
  std::vector<std::vector<int>> hist_;  // [band][bin]
  std::vector<int> count_;
};

class LosClassifier {
 public:
  explicit LosClassifier(const LosOptions& options) : options_(options) {}
  // One LineOfSight per satellite, in the order given. buses: extended boxes
  // in the antenna's ENU frame.
  std::vector<LineOfSight> Classify(const std::vector<Box3>& buses, const std::vector<SatDirection>& sats) const;
  // A satellite that Classify found LOS ("clear of the buses"), against the
  // possible buses (extended boxes, antenna ENU): NLOS when one blocks its
  // ray and its C/N0 is at least options().possible.drop_db below
  // profile's expected; else *los is left as it is, with the reason noted.
  // Returns whether it marked the satellite NLOS.
  bool ClassifyPossible(const std::vector<Box3>& possible, const SatDirection& sat, const Cn0Profile& profile,
                        LineOfSight* los) const;
  // Whether one of the possible buses (extended boxes, antenna ENU) blocks the satellite's ray.
  static bool PossibleBlocks(const std::vector<Box3>& possible, const SatDirection& sat);
  // A satellite Classify found near the boundary of a bus (near_boundary_by_signal):
  // NLOS when its signal is weak by the possible buses' C/N0 rule, else
  // left near the boundary, the C/N0 noted. Returns whether it marked it.
  bool ClassifyNearBoundary(const SatDirection& sat, const Cn0Profile& profile, LineOfSight* los) const;
  // A satellite ClassifyPossible or ClassifyNearBoundary marked, given its
  // pseudorange residual against the fix of the others (metres): it stays
  // NLOS when the residual is at least options().possible.min_excess_m,
  // else it is LOS again, the residual noted in the reason. Returns whether
  // it stays NLOS.
  bool ConfirmLate(double residual_m, LineOfSight* los) const;
  // A LOS satellite behind a possible bus that its C/N0 did not mark, given
  // its residual against the fix without the satellites the possible buses
  // block: NLOS when options().possible.strong_min_excess_m > 0 and the
  // residual is at least that, the residual noted. Returns whether it marked it.
  bool MarkStrongLate(double residual_m, LineOfSight* los) const;
  const LosOptions& options() const { return options_; }

 private:
  // The possible buses' C/N0 rule: weak for its elevation (false also when
  // it cannot tell: no C/N0, the elevation not learned); *note says why.
  bool WeakSignal(const SatDirection& s, const Cn0Profile& profile, std::string* note) const;
  LineOfSight Paper(const std::vector<Box3>& buses, const std::vector<SkyplotEdge>& edges, const SatDirection& s) const;
  LineOfSight Geometric(const std::vector<Box3>& buses, const SatDirection& s) const;
  LosOptions options_;
};

}  // namespace skygraph::perception
