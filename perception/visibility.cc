#include "perception/visibility.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace skygraph::perception {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
constexpr double kDeg = kPi / 180.0;
constexpr float kTanLimit = 2.0f;  // the beam table covers elevations up to atan(2) = 63 deg either way

inline float HorizontalRange(const Eigen::Vector3f& p) { return std::sqrt(p.x() * p.x() + p.y() * p.y()); }
// Bin of tan(elevation) = z / r (r: horizontal range) in the beam table.
inline size_t TanBin(float z, float r, float tan_scale) {
  const float t = r > 1e-6f ? z / r : (z > 0 ? kTanLimit : -kTanLimit);
  const float b = (std::min(std::max(t, -kTanLimit), kTanLimit) + kTanLimit) * tan_scale;
  return static_cast<size_t>(b + 0.5f);
}

// Does the ray from the sensor in direction d pass through the vehicle's
// own footprint before the range r (so that nothing beyond it can be seen)?
bool ThroughEgo(const CropOptions& crop, const Eigen::Vector3d& d, double r) {
  return crop.ego_box && crop.ego_box->SegmentCrosses(r * d);
}

// Outcome of one beam at a silhouette edge.
enum class EdgeBeam { kFree, kOccluded, kEgo, kContinues };

// Does the face go on above the cluster's top? Per column of the cluster, the
// beams over its highest return are followed up while each one's return lies
// on the same face: within continuation_m of that return along the face's
// normal (the box's width axis, or its length axis where the return is on the
// box's end face; both returns are of one firing, so no deskewing separates
// them) and no more than a column's width at that range, plus
// continuation_m, from it along the face. The top continues when it does
// so in at least min_cut_fraction of at least 3 columns; it is then the
// highest return of the columns it continues in, cut by the top beam when
// at least min_cut_fraction of them reach it.
void ContinueTop(const SensorScan& scan, const RangeImage& image, const SensorModel& model, const std::vector<int>& idx,
                 const std::vector<int>& point_rel, const std::vector<int>& point_row, int rel_lo, int rel_hi, int c0,
                 const OrientedBox& box, const VisibilityOptions& o, ClusterView* view) {
  const Points& raw = *scan.raw;
  const int rows = image.rows(), width = rel_hi - rel_lo + 1;
  std::vector<int> high_row(static_cast<size_t>(width), -1), high_point(static_cast<size_t>(width), -1);
  for (size_t k = 0; k < idx.size(); ++k) {
    const size_t c = static_cast<size_t>(point_rel[k] - rel_lo);
    if (point_row[k] > high_row[c]) {
      high_row[c] = point_row[k];
      high_point[c] = idx[k];
    }
  }
  const Eigen::Vector2d center = box.center_m.head<2>(), u = box.LengthAxis(), v = box.WidthAxis();
  const double col_rad = kTwoPi / image.columns();
  int checked = 0, continued = 0, to_top_beam = 0, best = -1, best_row = -1;
  for (int c = 0; c < width; ++c) {
    if (high_point[c] < 0) continue;
    ++checked;
    const Eigen::Vector2d p = raw[high_point[c]].head<2>().cast<double>();
    const double du = (p - center).dot(u), dv = (p - center).dot(v);
    // On the end face (an L-shaped box) the face's normal is the length axis.
    const bool end_face = box.width_m >= o.face_min_width_m && 0.5 * box.length_m - std::abs(du) < 0.5 * box.width_m - std::abs(dv);
    const Eigen::Vector2d normal = end_face ? u : v, along(-normal.y(), normal.x());
    const double along_tol = o.continuation_m + p.norm() * col_rad;
    int top = -1, r = high_row[c] + 1;
    for (; r < rows; ++r) {
      const int j = image.Nearest(c0 + rel_lo + c, r);
      if (j < 0 || scan.kind[j] != SensorScan::kObject) break;
      const Eigen::Vector2d w = raw[j].head<2>().cast<double>() - p;
      if (std::abs(w.dot(normal)) > o.continuation_m || std::abs(w.dot(along)) > along_tol) break;
      top = j;
    }
    if (top < 0) continue;
    ++continued;
    to_top_beam += r == rows;
    if (best < 0 || raw[top].z() > raw[best].z()) {
      best = top;
      best_row = r - 1;
    }
  }
  if (checked < 3 || continued < o.min_cut_fraction * checked) return;
  view->continued_top_z_m = raw[best].z();
  if (to_top_beam >= o.min_cut_fraction * continued) {
    view->top = Cut::kTopBeam;
  } else {
    view->top_gap_m = best_row + 1 < rows ? HorizontalRange(raw[best]) * std::tan(model.GapAbove(best_row)) : 0.0;
  }
}

}  // namespace

const char* CutName(Cut cut) {
  switch (cut) {
    case Cut::kNone: return "seen";
    case Cut::kTopBeam: return "top beam";
    case Cut::kLowestBeam: return "lowest beam";
    case Cut::kGround: return "ground";
    case Cut::kOccluder: return "occluder";
    case Cut::kCrop: return "crop";
    case Cut::kRange: return "max range";
    case Cut::kUnseen: return "unseen";
  }
  return "?";
}

std::string VisibilityOptions::Validate() const {
  if (!(column_deg >= 0.05 && column_deg <= 5.0)) return "visibility: column_deg must be in [0.05, 5]";
  if (!(look_deg >= 0.0 && look_m >= 0.0)) return "visibility: look_deg and look_m must be >= 0";
  if (!(occluder_margin_m >= 0.0 && continuation_m >= 0.0 && edge_tolerance_m >= 0.0)) {
    return "visibility: occluder_margin_m, continuation_m and edge_tolerance_m must be >= 0";
  }
  if (!(min_cut_fraction > 0.0 && min_cut_fraction <= 1.0)) return "visibility: min_cut_fraction must be in (0, 1]";
  if (!(face_min_width_m > 0.0)) return "visibility: face_min_width_m must be > 0";
  if (!(under_margin_m >= 0.0 && under_beams >= 1 && under_min_columns >= 1 && under_min_fraction >= 0.0)) {
    return "visibility: need under_margin_m >= 0, under_beams >= 1, under_min_columns >= 1, under_min_fraction >= 0";
  }
  if (blind_min_beams < 0) return "visibility: blind_min_beams must be >= 0";
  if (!(ground_cut_m >= 0.0 && max_hidden_bottom_m >= 0.0 && min_piece_length_m >= 0.0)) return "visibility: ground_cut_m, max_hidden_bottom_m and min_piece_length_m must be >= 0";
  return "";
}

std::string ClusterView::Describe() const {
  if (!analysed) return "not analysed";
  std::string s = std::string("top ") + CutName(top) + ", bottom " + CutName(bottom) + ", ends " + CutName(end_min) +
                  " / " + CutName(end_max) + ", width " + CutName(width) +
                  (under == Under::kOpen ? ", open under" : under == Under::kClosed ? ", closed under" : "");
  return s;
}

RangeImage::RangeImage(const SensorModel& model, double column_deg) : model_(&model) {
  columns_ = static_cast<int>(std::lround(360.0 / column_deg));
  column_rad_ = kTwoPi / columns_;
  rows_ = model.beams();
  // Beam of an elevation: the nearest one, tabulated on tan(elevation) in
  // steps of 1/2048 (0.03 deg near the horizon, a tenth of the densest beams').
  std::vector<double> bound;
  for (int k = 0; k + 1 < rows_; ++k) bound.push_back(std::tan(0.5 * (model.beam_elevation_rad[k] + model.beam_elevation_rad[k + 1])));
  constexpr int kBinsPerUnit = 2048;
  tan_scale_ = static_cast<float>(kBinsPerUnit);
  row_of_tan_.resize(static_cast<size_t>(2 * kTanLimit * kBinsPerUnit) + 1);
  for (size_t b = 0; b < row_of_tan_.size(); ++b) {
    const double t = static_cast<double>(b) / kBinsPerUnit - kTanLimit;
    row_of_tan_[b] = static_cast<uint8_t>(std::upper_bound(bound.begin(), bound.end(), t) - bound.begin());
  }
  // Pseudo-angle bin -> column: within quadrant q at fraction f, the azimuth is q * 90 deg + atan2(f, 1 - f).
  column_of_angle_.resize(static_cast<size_t>(4 * kAngleBins));
  for (size_t b = 0; b < column_of_angle_.size(); ++b) {
    const double a = (static_cast<double>(b) + 0.5) / kAngleBins;
    const double q = std::floor(a), f = a - q;
    const double az = q * 0.5 * kPi + std::atan2(f, 1.0 - f);
    column_of_angle_[b] = static_cast<int16_t>(std::min(columns_ - 1, static_cast<int>(az / column_rad_)));
  }
  object_.assign(static_cast<size_t>(columns_) * rows_, ObjectCell());
  ground_.assign(object_.size(), GroundCell());
}

Eigen::Vector3d RangeImage::CellDirection(int column, int row) const {
  const double az = (Wrap(column) + 0.5) * column_rad_, el = model_->beam_elevation_rad[static_cast<size_t>(row)];
  return Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
}

void RangeImage::Build(SensorScan* scan_ptr, const std::vector<float>& range_limit_m) {
  SensorScan& scan = *scan_ptr;
  scan_ = scan_ptr;
  // Only the wanted columns are cleared (and ever read). Per column, the
  // squared limits (an unwanted column takes nothing: a limit of 0 for the
  // objects, as a range of 0 compares, and below any range for the ground).
  float max_limit = 0.0f;
  limit2_.resize(static_cast<size_t>(columns_));
  ground_limit2_.resize(static_cast<size_t>(columns_));
  for (int c = 0; c < columns_; ++c) {
    const float l = range_limit_m[c];
    limit2_[c] = l * l;
    ground_limit2_[c] = l > 0.0f ? (l + kGroundReach_m) * (l + kGroundReach_m) : -1.0f;
    if (l <= 0.0f) continue;
    max_limit = std::max(max_limit, l);
    std::fill_n(object_.begin() + static_cast<long>(Index(c, 0)), rows_, ObjectCell());
    std::fill_n(ground_.begin() + static_cast<long>(Index(c, 0)), rows_, GroundCell());
  }
  // Returns farther than this from the sensor cannot be in the blind radius or the ego box.
  float ego_reach2 = 0.0f;
  if (scan.crop != nullptr) {
    if (scan.crop->blind_radius_m) ego_reach2 = *scan.crop->blind_radius_m * *scan.crop->blind_radius_m;
    if (scan.crop->ego_box) {
      const Eigen::Vector3f far = scan.crop->ego_box->min_m.cwiseAbs().cwiseMax(scan.crop->ego_box->max_m.cwiseAbs());
      ego_reach2 = std::max(ego_reach2, far.squaredNorm());
    }
  }
  const float max_limit2 = (max_limit + kGroundReach_m) * (max_limit + kGroundReach_m);
  // Everything the loop reads is held in locals: the stores through kind
  // (bytes, which may alias anything) would otherwise make the compiler
  // reload every member and vector bound on each point.
  const size_t n = scan.raw->size();
  const Eigen::Vector3f* raw = scan.raw->data();
  const Eigen::Vector3f* frame = scan.cropped_frame->data();
  const CropOptions& crop = *scan.crop;
  uint8_t* kind = scan.kind.data();
  const uint16_t* ring = scan.ring != nullptr && !scan.ring->empty() ? scan.ring->data() : nullptr;
  const int rows = rows_;
  const float* limit2 = limit2_.data();
  const float* ground_limit2 = ground_limit2_.data();
  ObjectCell* object = object_.data();
  point_cell_.resize(n);
  PointCell* point_cell = point_cell_.data();
  GroundCell* ground = ground_.data();
  const int16_t* column_of_angle = column_of_angle_.data();
  const size_t angle_bins = column_of_angle_.size();
  const uint8_t* row_of_tan = row_of_tan_.data();
  const float tan_scale = tan_scale_;
  // Row(p, i), with the horizontal range at hand.
  const auto row = [&](size_t i, float r2) {
    if (ring != nullptr && ring[i] < rows) return static_cast<int>(ring[i]);
    return static_cast<int>(row_of_tan[TanBin(raw[i].z(), std::sqrt(r2), tan_scale)]);
  };
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& p = raw[i];
    if (kind[i] == SensorScan::kOther) {
      // Not an object: an occluder only when it is the vehicle's own return.
      if (p.squaredNorm() > ego_reach2 + 1.0f) continue;
      if (p.x() * p.x() + p.y() * p.y() > max_limit2 || !InEgoCrop(frame[i], crop)) continue;
      kind[i] = SensorScan::kEgo;
    }
    const float r2 = p.x() * p.x() + p.y() * p.y();
    if (kind[i] == SensorScan::kGround) {
      if (r2 > max_limit2) continue;
      const int c = column_of_angle[AngleBin(p.x(), p.y(), angle_bins)];
      if (r2 > ground_limit2[c]) continue;
      const size_t k = static_cast<size_t>(c) * rows + row(i, r2);
      // Selections, not branches: whether a return is the cell's farthest
      // or nearest so far is as good as random, and a mispredicted branch
      // per return costs more than the stores.
      // (An empty cell's far_r2 is -1 and its near_r2 infinite.)
      GroundCell& g = ground[k];
      const bool farther = r2 > g.far_r2, nearer = r2 < g.near_r2;
      g.far = farther ? static_cast<int>(i) : g.far;
      g.far_r2 = farther ? r2 : g.far_r2;
      g.near = nearer ? static_cast<int>(i) : g.near;
      g.near_r2 = nearer ? r2 : g.near_r2;
      continue;
    }
    // An object (or the vehicle's own return): its cell is kept for
    // CellOf, written for every one (no clearing of the whole array).
    point_cell[i] = PointCell();
    if (r2 > max_limit2) continue;
    const int c = column_of_angle[AngleBin(p.x(), p.y(), angle_bins)];
    if (r2 > limit2[c]) continue;
    const int r = row(i, r2);
    ObjectCell& o = object[static_cast<size_t>(c) * rows + r];
    const bool nearer = r2 < o.r2;
    o.r2 = nearer ? r2 : o.r2;
    o.nearest = nearer ? static_cast<int>(i) : o.nearest;
    point_cell[i] = PointCell{static_cast<int16_t>(c), static_cast<int16_t>(r)};
  }
}

int RangeImage::Row(const Eigen::Vector3f& p, int raw_index) const {
  const std::vector<uint16_t>* ring = scan_->ring;
  if (ring != nullptr && !ring->empty() && (*ring)[raw_index] < rows_) return (*ring)[raw_index];
  return RowOfElevation(p.z(), HorizontalRange(p));
}

int RangeImage::RowOfElevation(float z, float r) const { return row_of_tan_[TanBin(z, r, tan_scale_)]; }

void RangeImage::Want(const OrientedBox& box, int extra, float margin_m, std::vector<float>* range_limit_m) const {
  const std::vector<Eigen::Vector3d> corners = box.Corners();
  const int c0 = Column(box.center_m.cast<float>());
  int lo = 0, hi = 0;
  double far = 0.0;
  for (int k = 0; k < 4; ++k) {
    int d = Column(corners[k].cast<float>()) - c0;
    if (d > columns_ / 2) d -= columns_;
    if (d < -columns_ / 2) d += columns_;
    lo = std::min(lo, d);
    hi = std::max(hi, d);
    far = std::max(far, corners[k].head<2>().norm());
  }
  const float limit = static_cast<float>(far) + margin_m;
  if (hi - lo + 2 * extra >= columns_ || box.center_m.head<2>().norm() < 0.5 * box.length_m) {
    for (float& l : *range_limit_m) l = std::max(l, limit);  // around the sensor
    return;
  }
  for (int d = lo - extra; d <= hi + extra; ++d) {
    float& l = (*range_limit_m)[static_cast<size_t>(Wrap(c0 + d))];
    l = std::max(l, limit);
  }
}

ClusterView AnalyseCluster(const SensorScan& scan, const RangeImage& image, const SensorModel& model,
                           const std::vector<int>& idx, const OrientedBox& box, double ground_z_m, const CropOptions& crop,
                           const VisibilityOptions& o) {
  ClusterView view;
  view.analysed = true;
  if (idx.empty()) return view;
  const Points& raw = *scan.raw;
  const int columns = image.columns(), rows = image.rows();
  const double col_rad = kTwoPi / columns;
  const int c0 = image.Column(box.center_m.cast<float>());
  const auto rel = [&](int c) {
    int d = c - c0;
    if (d >= columns / 2) d -= columns;
    if (d < -columns / 2) d += columns;
    return d;
  };
  // Per beam: the extreme columns (and their points); per column: the lowest beam.
  struct BeamExtent {
    int lo = std::numeric_limits<int>::max(), hi = std::numeric_limits<int>::min();
    int lo_point = -1, hi_point = -1;
  };
  std::vector<BeamExtent> beam(static_cast<size_t>(rows));
  std::vector<int> point_rel(idx.size()), point_row(idx.size());
  int rel_lo = std::numeric_limits<int>::max(), rel_hi = std::numeric_limits<int>::min();
  int row_lo = rows, row_hi = -1, top_point = idx[0];
  float range_min = std::numeric_limits<float>::infinity();
  for (size_t k = 0; k < idx.size(); ++k) {
    const Eigen::Vector3f& p = raw[idx[k]];
    const RangeImage::PointCell cell = image.CellOf(idx[k]);
    const int d = rel(cell.column >= 0 ? cell.column : image.Column(p));
    const int r = cell.column >= 0 ? cell.row : image.Row(p, idx[k]);
    point_rel[k] = d;
    point_row[k] = r;
    BeamExtent& b = beam[r];
    if (d < b.lo) {
      b.lo = d;
      b.lo_point = idx[k];
    }
    if (d > b.hi) {
      b.hi = d;
      b.hi_point = idx[k];
    }
    rel_lo = std::min(rel_lo, d);
    rel_hi = std::max(rel_hi, d);
    row_lo = std::min(row_lo, r);
    if (r > row_hi || (r == row_hi && p.z() > raw[top_point].z())) top_point = idx[k];
    row_hi = std::max(row_hi, r);
    range_min = std::min(range_min, HorizontalRange(p));
  }
  view.range_m = range_min;

  // Top: the highest beam hits the cluster (the object may go on above it).
  if (row_hi == rows - 1) {
    view.top = Cut::kTopBeam;
  } else {
    view.top_gap_m = HorizontalRange(raw[top_point]) * std::tan(model.GapAbove(row_hi));
    if (o.top_continuation) ContinueTop(scan, image, model, idx, point_rel, point_row, rel_lo, rel_hi, c0, box, o, &view);
  }

  // Bottom: the lowest beam, the ground band, or nearer returns just below.
  const int width = rel_hi - rel_lo + 1;
  std::vector<int> low_row(static_cast<size_t>(width), rows), low_point(static_cast<size_t>(width), -1);
  if (row_lo > 0) {
    for (size_t k = 0; k < idx.size(); ++k) {
      const int c = point_rel[k] - rel_lo;
      if (point_row[k] < low_row[c]) {
        low_row[c] = point_row[k];
        low_point[c] = idx[k];
      }
    }
  }
  if (row_lo == 0) {
    view.bottom = Cut::kLowestBeam;
  } else if (box.BottomZ() - ground_z_m <= o.ground_cut_m) {
    view.bottom = Cut::kGround;
  } else {
    int checked = 0, occluded = 0, ego = 0;
    for (int c = 0; c < width; ++c) {
      if (low_point[c] < 0 || low_row[c] == 0) continue;
      ++checked;
      const int j = image.Nearest(c0 + rel_lo + c, low_row[c] - 1);
      if (j < 0 && ThroughEgo(crop, image.CellDirection(c0 + rel_lo + c, low_row[c] - 1), raw[low_point[c]].norm())) {
        ++occluded;
        ++ego;  // below it, the rays end on the vehicle itself
        continue;
      }
      if (j < 0 || HorizontalRange(raw[j]) >= HorizontalRange(raw[low_point[c]]) - o.occluder_margin_m) continue;
      ++occluded;
      ego += scan.kind[j] == SensorScan::kEgo;
    }
    if (checked > 0 && occluded >= o.min_cut_fraction * checked) view.bottom = 2 * ego > occluded ? Cut::kCrop : Cut::kOccluder;
  }
  // Under it: the road behind its face in the beams just below its lowest returns?
  if (view.bottom == Cut::kNone || view.bottom == Cut::kGround) {
    int open = 0, closed = 0;
    for (int c = 0; c < width; ++c) {
      if (low_point[c] < 0 || low_row[c] == 0) continue;
      const int col = c0 + rel_lo + c;
      const float range = HorizontalRange(raw[low_point[c]]);
      // Just below it, the view ends on something nearer or on the vehicle itself: this column cannot tell.
      const int j = image.Nearest(col, low_row[c] - 1);
      if ((j >= 0 && HorizontalRange(raw[j]) < range - o.occluder_margin_m) ||
          ThroughEgo(crop, image.CellDirection(col, low_row[c] - 1), raw[low_point[c]].norm())) {
        continue;
      }
      // The road behind the face (seen under it), or the face's own foot on the road.
      bool is_open = false, foot = false;
      for (int r = low_row[c] - 1; r >= std::max(0, low_row[c] - o.under_beams); --r) {
        for (int g : {image.FarGround(col, r), image.NearGround(col, r)}) {
          if (g < 0) continue;
          const double d = HorizontalRange(raw[g]) - range;
          is_open = is_open || d > o.under_margin_m;
          foot = foot || (std::abs(d) <= o.under_margin_m && raw[g].z() - ground_z_m <= o.ground_cut_m);
        }
      }
      open += is_open;
      closed += !is_open && foot;
    }
    const int judged = open + closed;
    if (judged >= o.under_min_columns) {
      view.under = open >= std::max(o.under_min_columns, static_cast<int>(o.under_min_fraction * judged)) ? ClusterView::Under::kOpen
                                                                                                        : ClusterView::Under::kClosed;
    }
  }

  // The two silhouette edges, and which extent of the box each one bounds.
  const Eigen::Vector2d c = box.center_m.head<2>(), u = box.LengthAxis(), v = box.WidthAxis();
  const double s_u = -c.dot(u), s_v = -c.dot(v);  // the sensor in the box's axes
  const double hl = 0.5 * box.length_m, hw = 0.5 * box.width_m;
  const bool thin = box.width_m < o.face_min_width_m;
  const double az_c = std::atan2(c.y(), c.x());
  int corner_lo = 0, corner_hi = 0;
  double a_lo = 1e9, a_hi = -1e9;
  for (int k = 0; k < 4; ++k) {
    const double su = (k & 1) ? 1.0 : -1.0, sv = (k & 2) ? 1.0 : -1.0;
    const Eigen::Vector2d p = c + su * hl * u + sv * hw * v;
    double a = std::atan2(p.y(), p.x()) - az_c;
    while (a > kPi) a -= kTwoPi;
    while (a <= -kPi) a += kTwoPi;
    if (a < a_lo) {
      a_lo = a;
      corner_lo = k;
    }
    if (a > a_hi) {
      a_hi = a;
      corner_hi = k;
    }
  }
  const double near_u = s_u >= 0 ? 1.0 : -1.0, near_v = s_v >= 0 ? 1.0 : -1.0;
  struct Edge {
    int dir;              // -1: the low-azimuth edge, +1: the high one
    int target;           // -1: end_min, +1: end_max, 0: width
    Eigen::Vector2d line_point, line_dir;  // the face it bounds
  };
  std::vector<Edge> edges;
  for (const auto& [dir, corner] : {std::pair<int, int>{-1, corner_lo}, std::pair<int, int>{+1, corner_hi}}) {
    const double su = (corner & 1) ? 1.0 : -1.0;
    Edge e{dir, 0, c, u};
    if (thin || std::abs(s_u) <= hl || su != near_u) {
      e.target = su > 0 ? 1 : -1;
      e.line_point = c + (thin ? 0.0 : near_v * hw) * v;
      e.line_dir = u;
    } else {
      e.target = 0;
      e.line_point = c + su * hl * u;
      e.line_dir = v;
    }
    edges.push_back(e);
  }
  view.width = thin ? Cut::kUnseen : Cut::kNone;
  if (!thin && std::abs(s_v) <= hw && std::abs(s_u) > hl) {
    // Seen end-on: the far end is behind the end face.
    (near_u > 0 ? view.end_min : view.end_max) = Cut::kUnseen;
  }
  for (const Edge& e : edges) {
    const int edge_rel = e.dir < 0 ? rel_lo : rel_hi;
    int n = 0, occluded = 0, ego = 0, continues = 0;
    int extreme_point = -1;
    for (int r = 0; r < rows; ++r) {
      const BeamExtent& b = beam[r];
      if (b.lo_point < 0) continue;
      const int ext = e.dir < 0 ? b.lo : b.hi;
      const int point = e.dir < 0 ? b.lo_point : b.hi_point;
      const double range = HorizontalRange(raw[point]);
      const int tol = std::max(1, static_cast<int>(std::ceil(o.edge_tolerance_m / (std::max(range, 0.5) * col_rad))));
      if (std::abs(ext - edge_rel) > tol) continue;
      if (ext == edge_rel && extreme_point < 0) extreme_point = point;
      ++n;
      const int look = std::max(1, static_cast<int>(std::ceil(std::max(o.look_deg * kDeg, o.look_m / std::max(range, 0.5)) / col_rad)));
      EdgeBeam outcome = EdgeBeam::kFree;
      // Past the edge the rays end on the vehicle itself (within its blind radius: no return)?
      if (ThroughEgo(crop, image.CellDirection(c0 + ext + e.dir, r), raw[point].norm())) outcome = EdgeBeam::kEgo;
      for (int dc = 1; dc <= look && outcome == EdgeBeam::kFree; ++dc) {
        const int j = image.Nearest(c0 + ext + e.dir * dc, r);
        if (j < 0) continue;
        const Eigen::Vector3f& q = raw[j];
        const double rq = HorizontalRange(q);
        if (rq < range - o.occluder_margin_m) {
          outcome = scan.kind[j] == SensorScan::kEgo ? EdgeBeam::kEgo : EdgeBeam::kOccluded;
        } else if (scan.kind[j] == SensorScan::kObject) {
          const Eigen::Vector2d w = q.head<2>().cast<double>() - e.line_point;
          const double off = std::abs(w.x() * e.line_dir.y() - w.y() * e.line_dir.x());
          if (off < o.continuation_m) outcome = EdgeBeam::kContinues;
        }
        break;
      }
      occluded += outcome == EdgeBeam::kOccluded;
      ego += outcome == EdgeBeam::kEgo;
      continues += outcome == EdgeBeam::kContinues;
    }
    Cut cut = Cut::kNone;
    if (n > 0 && occluded + ego + continues >= o.min_cut_fraction * n) {
      if (occluded + ego >= continues) cut = ego > occluded ? Cut::kCrop : Cut::kOccluder;
      else cut = Cut::kUnseen;
    }
    if (cut == Cut::kNone && o.blind_min_beams > 0 && row_lo > 0) {
      // Past the edge, no return at all on the beams under the cluster that
      // return just inside it: something within the blind radius stops them.
      const auto any = [&](int col, int r) {
        return image.Nearest(col, r) >= 0 || image.FarGround(col, r) >= 0 || image.NearGround(col, r) >= 0;
      };
      int inside = 0, blind = 0;
      for (int r = 0; r < row_lo; ++r) {
        const int edge_col = c0 + edge_rel;
        if (!any(edge_col, r) && !any(edge_col - e.dir, r)) continue;
        ++inside;
        const bool out = any(edge_col + e.dir, r) || any(edge_col + 2 * e.dir, r);
        if (!out && !ThroughEgo(crop, image.CellDirection(edge_col + e.dir, r), view.range_m)) ++blind;
      }
      if (blind >= o.blind_min_beams && blind >= o.min_cut_fraction * inside) cut = Cut::kOccluder;
    }
    if (cut == Cut::kNone && extreme_point >= 0) {
      // The face continuing past the edge would enter the crop or leave the range.
      const Eigen::Vector3f& p = raw[extreme_point];
      for (double sign : {-1.0, 1.0}) {
        const Eigen::Vector2d q2 = p.head<2>().cast<double>() + sign * 0.5 * e.line_dir;
        double a = std::atan2(q2.y(), q2.x()) - std::atan2(p.y(), p.x());
        while (a > kPi) a -= kTwoPi;
        while (a <= -kPi) a += kTwoPi;
        if (a * e.dir <= 0) continue;  // not outwards
        const Eigen::Vector3f q(static_cast<float>(q2.x()), static_cast<float>(q2.y()), p.z());
        if (InEgoCrop(q, crop)) cut = Cut::kCrop;
        else if (q2.norm() > crop.max_range_m) cut = Cut::kRange;
      }
    }
    Cut* slot = e.target == 0 ? &view.width : (e.target < 0 ? &view.end_min : &view.end_max);
    if (cut != Cut::kNone && (*slot == Cut::kNone || (e.target == 0 && *slot == Cut::kUnseen))) *slot = cut;
  }
  return view;
}

}  // namespace skygraph::perception
