#include "perception/bus_classifier.h"

#include <algorithm>
#include <cstdio>

namespace skygraph::perception {
namespace {

std::string Out(const char* what, double v, const char* rel, double bound) {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "%s %.2f m %s %.2f", what, v, rel, bound);
  return buf;
}

std::string Range(const char* what, const Interval& i, double a, double b) {
  char buf[160];
  if (i.hi == std::numeric_limits<double>::infinity()) {
    std::snprintf(buf, sizeof(buf), "%s >= %.2f m (cut) outside %.2f-%.2f", what, i.lo, a, b);
  } else {
    std::snprintf(buf, sizeof(buf), "%s %.2f-%.2f m outside %.2f-%.2f", what, i.lo, i.hi, a, b);
  }
  return buf;
}

}  // namespace

std::string BusClassOptions::Validate() const {
  if (!(min_length_m >= 0 && min_length_m <= max_length_m)) return "bus class: need 0 <= min_length_m <= max_length_m";
  if (!(min_width_m >= 0 && min_width_m <= max_width_m)) return "bus class: need 0 <= min_width_m <= max_width_m";
  if (!(min_height_m >= 0 && min_height_m <= max_height_m)) return "bus class: need 0 <= min_height_m <= max_height_m";
  if (!(max_bottom_above_ground_m >= 0)) return "bus class: max_bottom_above_ground_m must be >= 0";
  if (min_points < 1) return "bus class: min_points must be >= 1";
  if (!(min_seen_height_m >= 0)) return "bus class: min_seen_height_m must be >= 0";
  if (!(size_tolerance_m >= 0 && cut_min_length_m >= 0 && possible_min_length_m >= 0)) {
    return "bus class: size_tolerance_m, cut_min_length_m and possible_min_length_m must be >= 0";
  }
  if (!(tall_min_height_m >= 0 && tall_min_width_m >= 0 && tall_min_length_m >= 0 && tall_min_band_fill >= 0)) {
    return "bus class: the tall_* values must be >= 0";
  }
  return "";
}

const char* BusEvidenceName(BusEvidence e) {
  switch (e) {
    case BusEvidence::kNone: return "none";
    case BusEvidence::kSide: return "side";
    case BusEvidence::kCutSide: return "cut side";
    case BusEvidence::kEndOn: return "end-on";
  }
  return "?";
}

SeenSize SizeFromView(const OrientedBox& b, double ground_z_m, const ClusterView& v, const BusClassOptions& o) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double tol = o.size_tolerance_m;
  SeenSize s;
  s.length_m = {std::max(b.length_m - tol, v.continued_length_m), v.CutEnds() > 0 ? kInf : b.length_m + tol};
  s.width_m = {b.width_m, v.width != Cut::kNone ? kInf : b.width_m};  // max_width_m allows for mirrors already
  const double top = v.TopZ(b) - ground_z_m, bottom = b.BottomZ() - ground_z_m;
  s.top_m = {top - tol, v.top != Cut::kNone ? kInf : top + v.top_gap_m + tol};
  s.bottom_m = {v.bottom != Cut::kNone && v.bottom != Cut::kGround ? 0.0 : bottom - tol, bottom};
  return s;
}

BusDecision ClassifyBus(const OrientedBox& b, int points, double ground_z_m, const ClusterView& view,
                        const BusClassOptions& o, double band_u_m, double band_v_m) {
  return ClassifyBus(b, points, ground_z_m, view, o, [&] { return std::make_pair(band_u_m, band_v_m); });
}

BusDecision ClassifyBus(const OrientedBox& b, int points, double ground_z_m, const ClusterView& view,
                        const BusClassOptions& o, const std::function<std::pair<double, double>()>& band_of) {
  BusDecision d;
  if (points < o.min_points) {
    d.why_not = "points " + std::to_string(points) + " < " + std::to_string(o.min_points);
    return d;
  }
  if (b.height_m < o.min_seen_height_m) {
    d.why_not = Out("seen height", b.height_m, "<", o.min_seen_height_m);
    return d;
  }
  const SeenSize s = SizeFromView(b, ground_z_m, view, o);
  if (s.bottom_m.lo > o.max_bottom_above_ground_m) {
    d.why_not = Out("bottom above ground", s.bottom_m.lo, ">", o.max_bottom_above_ground_m);
    return d;
  }
  if (!s.top_m.Meets(o.min_height_m, o.max_height_m)) {
    d.why_not = Range("top above ground", s.top_m, o.min_height_m, o.max_height_m);
    return d;
  }
  if (view.under == ClusterView::Under::kClosed) {
    d.why_not = "closed under: the rays below it end in front of its face (a wall, not a vehicle on wheels)";
    return d;
  }
  const double seen_top = view.TopZ(b) - ground_z_m;
  const bool tall = o.tall_min_height_m > 0.0 && seen_top >= o.tall_min_height_m;
  // The box as a bus side on (length along the box) or as its end face (swapped).
  const bool side_ok = s.length_m.Meets(o.min_length_m, o.max_length_m) && s.width_m.Meets(o.min_width_m, o.max_width_m);
  const bool end_ok = s.width_m.Meets(o.min_length_m, o.max_length_m) && s.length_m.Meets(o.min_width_m, o.max_width_m);
  if (!side_ok && !end_ok) {
    d.why_not = !s.length_m.Meets(o.min_length_m, o.max_length_m)
                    ? Range("length", s.length_m, o.min_length_m, o.max_length_m)
                    : Range("width", s.width_m, o.min_width_m, o.max_width_m);
    return d;
  }
  if (side_ok && b.length_m >= o.min_length_m && view.CutEnds() < 2) {
    d.evidence = BusEvidence::kSide;
    return d;
  }
  if (side_ok && o.cut_min_length_m > 0.0 && view.CutEnds() == 1 && b.length_m >= o.cut_min_length_m &&
      (view.top == Cut::kTopBeam || tall)) {
    d.evidence = BusEvidence::kCutSide;
    return d;
  }
  if (tall) {
    const double face = b.width_m >= o.tall_min_width_m ? b.width_m : b.length_m;  // across the view
    const bool single_face = b.width_m < o.tall_min_width_m;
    const auto [band_u_m, band_v_m] = band_of();
    const double band = single_face ? band_u_m : band_v_m;
    // Its edges: the box's ends for a single face, its width's far edge for an L-shape.
    const bool edge_cut = single_face ? view.CutEnds() > 0 : (view.width != Cut::kNone && view.width != Cut::kUnseen);
    const bool wide = face >= o.tall_min_width_m && face <= o.max_width_m && !(o.tall_face_edges_seen && edge_cut);
    const bool long_enough = single_face ? end_ok : (side_ok && b.length_m >= o.tall_min_length_m);
    if (wide && long_enough && band >= o.tall_min_band_fill * face) {
      d.evidence = BusEvidence::kEndOn;
      d.end_face = single_face;
      return d;
    }
    if (wide && long_enough) {
      d.why_not = Out("length", b.length_m, "<", o.min_length_m) + "; tall but lower band " +
                  Out("width", std::max(band, 0.0), "<", o.tall_min_band_fill * face);
      return d;
    }
  }
  if (side_ok && view.CutEnds() == 2) {
    d.why_not = Out("length", b.length_m, "<", o.min_length_m) + " with both ends cut (a wall between occluders?)";
  } else if (side_ok && view.CutEnds() == 1 && b.length_m >= o.cut_min_length_m) {
    d.why_not = "one end cut but " + Out("top above ground", seen_top, "<", o.tall_min_height_m) + " and not cut";
  } else if (side_ok && view.CutEnds() == 1) {
    d.why_not = Out("length", b.length_m, "<", o.cut_min_length_m) + " with one end cut";
    d.possible = o.possible_min_length_m > 0.0 && b.length_m >= o.possible_min_length_m &&
                 (view.top == Cut::kTopBeam || tall) &&
                 (view.under == ClusterView::Under::kOpen ||
                  (o.possible_near_face && view.under == ClusterView::Under::kUnknown && view.bottom == Cut::kLowestBeam));
    if (d.possible) d.why_not += " (possible: a truck could look the same)";
  } else {
    d.why_not = Out("length", b.length_m, "<", o.min_length_m);
  }
  return d;
}

std::string WhyNotBus(const OrientedBox& b, int points, double ground_z_m, const BusClassOptions& o,
                      double lower_band_width_m) {
  ClusterView measured;
  measured.analysed = false;
  return ClassifyBus(b, points, ground_z_m, measured, o, -1.0, lower_band_width_m).why_not;
}

}  // namespace skygraph::perception
