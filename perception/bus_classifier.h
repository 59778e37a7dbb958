// Step 5: is a cluster a bus? (eq. (2)-(3), made aware of what the sensor
// cannot see, issue 8). docs/perception.md "Step 5" gives the reasoning.
//
// The sizes are intervals: a measured extent is its value within
// size_tolerance_m; an extent cut by the sensor (visibility.h) is at least
// what is seen, with no upper bound. Heights are of the object's top above
// the ground under it (a measured top lies between its beam and the next
// one up), the bottom's height above the ground is at most what is seen
// when the bottom is cut. A cluster is compatible with a bus when every
// interval meets the bus's range: length 10.5-14.5 m, width 0-2.75 m (or
// the two swapped: an end face seen), top 2.0-4.6 m above the ground, bottom
// at most 1.0 m above it.
//
// Compatible is not enough: a box truck whose end is hidden is compatible
// too. A compatible cluster is a bus when what is seen rules out the other
// vehicles of a street (cars 4.6 x 1.8 x 1.5 m, vans 5.3 x 2.0 x 2.3 m, box
// trucks up to 7.5-8 m long and 3.6 m high):
//   side      the seen length is a bus's (>= min_length_m, 10.5 m), at most one end cut;
//   cut side  exactly one end is cut, the seen length is at least
//             cut_min_length_m (8.5 m, longer than a box truck) and the top
//             may reach tall_min_height_m (3.8 m, higher than a box truck);
//   end-on    the seen top is at least tall_min_height_m (3.8 m), the face
//             across the view is a bus's width (tall_min_width_m 2.2 m to
//             max_width_m), at least tall_min_length_m long the other way
//             (or a single end face), and its lower band (0.3-1.5 m above the
//             ground) spans at least tall_min_band_fill of that width: a
//             vehicle body, not a tree trunk or a sign pole under a wide top.
// Possible (not a bus, issue 8): a face compatible with a bus whose one end
// is cut and whose top is cut by the top beam (or tall), but shorter than
// cut_min_length_m, at least possible_min_length_m long, with the road seen
// under it (a vehicle on wheels, not a wall behind parked cars), or, with
// possible_near_face (off by default), a face so near that its bottom is cut by the lowest
// beam (no ray passes under it, so the road cannot be seen there; a wall
// behind parked cars has its bottom cut by the cars instead): a bus whose rear
// the sensor's own vehicle or a car in front hides looks the same as a box
// truck or a van with an end hidden. Its extended box is kept apart: a
// satellite behind it only is marked NLOS when its signal says so too
// (perception/skyplot.h, LosClassifier::ClassifyPossible).
// A building wall is longer than a bus when its ends are seen, and taller
// than one where its top is cut above 5 m; a wall seen between two occluders
// (both ends cut) is not taken for a bus.
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <utility>

#include "perception/oriented_box.h"
#include "perception/visibility.h"

namespace skygraph::perception {

struct BusClassOptions {
  double min_length_m = 10.5;     // shortest bus, metres
  double max_length_m = 14.5;     // longest bus, metres (rejects building faces, rows of parked cars)
  double min_width_m = 0.0;       // metres (a single face seen: any width)
  double max_width_m = 2.75;      // widest bus incl. mirrors, metres
  double min_height_m = 2.0;      // lowest bus top above the ground, metres
  double max_height_m = 4.6;      // highest bus top above the ground, metres (double-deckers: 4.4 m)
  double max_bottom_above_ground_m = 1.0;  // a bus stands on the road, metres
  int min_points = 30;            // fewer points cannot give a reliable size
  double min_seen_height_m = 0.5; // a thinner band (one beam of something far) cannot give a reliable size, metres
  double size_tolerance_m = 0.3;  // a measured extent is its value within this, metres
  double cut_min_length_m = 8.5;  // "cut side": the seen length when one end is cut, metres (0: off)
  double possible_min_length_m = 3.5;  // "possible": the seen length when one end is cut, metres (0: off)
  bool possible_near_face = false;     // "possible" also when the lowest beam cuts the bottom (no road seen under)
  // "End-on": tall_min_height_m = 0 turns it off.
  double tall_min_height_m = 3.8;   // metres above the ground
  double tall_min_width_m = 2.2;    // metres
  double tall_min_length_m = 2.0;   // metres
  double tall_min_band_fill = 0.8;  // fraction of the face width
  // End-on: the face across the view must be measured at both edges (neither
  // cut by an occluder, the crop or the range): a face whose edge is cut may
  // be wider than a bus (a building's facade seen in the gap between the
  // vehicle's own body and the next block). false: its seen width decides.
  bool tall_face_edges_seen = true;
  std::string Validate() const;
};

// [lo, hi] in metres; hi = +inf when unbounded.
struct Interval {
  double lo = 0.0;
  double hi = std::numeric_limits<double>::infinity();
  bool Meets(double a, double b) const { return lo <= b && hi >= a; }
};

// What the view says about the object's true size.
struct SeenSize {
  Interval length_m;  // along the box's length axis
  Interval width_m;
  Interval top_m;     // top above the ground
  Interval bottom_m;  // bottom above the ground
};
SeenSize SizeFromView(const OrientedBox& box, double ground_z_m, const ClusterView& view, const BusClassOptions& options);

// How a bus was recognised.
enum class BusEvidence { kNone, kSide, kCutSide, kEndOn };
const char* BusEvidenceName(BusEvidence evidence);

struct BusDecision {
  BusEvidence evidence = BusEvidence::kNone;
  bool end_face = false;  // the length axis of the box is across the bus (only an end face is seen)
  bool possible = false;  // not a bus, but compatible with one as far as the sensor can see (see above)
  std::string why_not;    // "" for a bus, else why not (e.g. "length 4.30 m < 10.50")
  bool bus() const { return evidence != BusEvidence::kNone; }
};

// band_u_m, band_v_m: the extent along the box's length and width axes of
// its points 0.3-1.5 m above the ground (negative: none).
BusDecision ClassifyBus(const OrientedBox& box, int points, double ground_z_m, const ClusterView& view,
                        const BusClassOptions& options, double band_u_m, double band_v_m);
// The same, with the band measured only when a rule asks for it (the end-on
// rule of a tall face; most clusters are decided before): band() returns
// {band_u_m, band_v_m}.
BusDecision ClassifyBus(const OrientedBox& box, int points, double ground_z_m, const ClusterView& view,
                        const BusClassOptions& options, const std::function<std::pair<double, double>()>& band);

// Shorthand for a cluster of which nothing is cut (every extent measured).
std::string WhyNotBus(const OrientedBox& box, int points, double ground_z_m, const BusClassOptions& options,
                      double lower_band_width_m = -1.0);
inline bool IsBus(const OrientedBox& box, int points, double ground_z_m, const BusClassOptions& options,
                  double lower_band_width_m = -1.0) {
  return WhyNotBus(box, points, ground_z_m, options, lower_band_width_m).empty();
}

}  // namespace skygraph::perception
