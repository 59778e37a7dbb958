#include "perception/segmentation.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace skygraph::perception {
namespace {
inline int FastFloor(float v) {
  const int i = static_cast<int>(v);
  return i - (v < static_cast<float>(i) ? 1 : 0);
}
}  // namespace

bool AxisBox::SegmentCrosses(const Eigen::Vector3d& p) const {
  double t0 = 0.0, t1 = 1.0;
  for (int k = 0; k < 3; ++k) {
    const double lo = min_m[k], hi = max_m[k];
    if (std::abs(p[k]) < 1e-12) {
      if (0.0 < lo || 0.0 > hi) return false;
      continue;
    }
    double a = lo / p[k], b = hi / p[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return false;
  }
  return true;
}

std::string CropOptions::Validate() const {
  if (!(max_range_m > 0.0f)) return "crop: max_range_m must be > 0";
  if (!(min_z_m < max_z_m)) return "crop: min_z_m must be < max_z_m";
  if (ego_box) {
    for (int i = 0; i < 3; ++i) {
      if (!(ego_box->min_m[i] <= ego_box->max_m[i])) return "crop: ego_box min must be <= max on every axis";
    }
  }
  if (blind_radius_m && !(*blind_radius_m >= 0.0f && *blind_radius_m < max_range_m)) {
    return "crop: blind_radius_m must be in [0, max_range_m)";
  }
  return "";
}

std::string GroundOptions::Validate() const {
  if (!(cell_m > 0.05f)) return "ground: cell_m must be > 0.05 m";
  if (!(height_m >= 0.0f)) return "ground: height_m must be >= 0";
  if (!(slope >= 0.0f) || !(rise_m >= 0.0f) || !(floor_m >= 0.0f)) return "ground: slope, rise_m and floor_m must be >= 0";
  if (!(mode_min_range_m < mode_max_range_m)) return "ground: mode_min_range_m must be < mode_max_range_m";
  if (expected_z0_m && !std::isfinite(*expected_z0_m)) return "ground: expected_z0_m must be finite";
  if (!(expected_window_m > 0.0f)) return "ground: expected_window_m must be > 0";
  return "";
}

void Crop(const Points& in, const CropOptions& o, Points* out, std::vector<int>* index) {
  out->resize(in.size());
  if (index != nullptr) index->resize(in.size());
  // The options in locals: the stores below (floats) could alias them, and
  // the compiler would reload each one on every point.
  const float r2 = o.max_range_m * o.max_range_m;
  const float blind2 = o.blind_radius_m ? *o.blind_radius_m * *o.blind_radius_m : -1.0f;
  const float min_z = o.min_z_m, max_z = o.max_z_m;
  const bool has_box = o.ego_box.has_value();
  const AxisBox box = has_box ? *o.ego_box : AxisBox();
  const size_t count = in.size();
  const Eigen::Vector3f* src = in.data();
  Eigen::Vector3f* dst = out->data();
  int* kept = index != nullptr ? index->data() : nullptr;
  size_t n = 0;
  for (size_t i = 0; i < count; ++i) {
    const Eigen::Vector3f& p = src[i];
    if (p.z() < min_z || p.z() > max_z) continue;
    if (p.x() * p.x() + p.y() * p.y() > r2) continue;
    if (p.squaredNorm() < blind2) continue;
    if (has_box && box.Contains(p)) continue;
    if (kept != nullptr) kept[n] = static_cast<int>(i);
    dst[n++] = p;
  }
  out->resize(n);
  if (index != nullptr) index->resize(n);
}

void VoxelDownsample(const Points& in, float voxel_m, Points* out, std::vector<int>* index) {
  out->clear();
  if (index != nullptr) index->clear();
  if (in.empty()) return;
  const float inv = 1.0f / voxel_m;
  std::vector<std::pair<uint64_t, uint32_t>> keys(in.size());
  for (size_t i = 0; i < in.size(); ++i) {
    const auto q = [&](float v) { return static_cast<uint64_t>(static_cast<int64_t>(std::floor(v * inv)) + (1 << 20)) & 0x1FFFFF; };
    keys[i] = {(q(in[i].x()) << 42) | (q(in[i].y()) << 21) | q(in[i].z()), static_cast<uint32_t>(i)};
  }
  std::sort(keys.begin(), keys.end());
  for (size_t i = 0; i < keys.size();) {
    size_t j = i;
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    for (; j < keys.size() && keys[j].first == keys[i].first; ++j) sum += in[keys[j].second];
    out->push_back(sum / static_cast<float>(j - i));
    if (index != nullptr) index->push_back(static_cast<int>(keys[i].second));
    i = j;
  }
}

float GroundModel::LowestIn(float x0, float x1, float y0, float y1) const {
  if (cells == 0) return z0_m;
  const int cx0 = std::max(0, FastFloor((x0 + range_m) / cell_m)), cx1 = std::min(cells - 1, FastFloor((x1 + range_m) / cell_m));
  const int cy0 = std::max(0, FastFloor((y0 + range_m) / cell_m)), cy1 = std::min(cells - 1, FastFloor((y1 + range_m) / cell_m));
  float m = std::numeric_limits<float>::infinity();
  for (int cy = cy0; cy <= cy1; ++cy) {
    for (int cx = cx0; cx <= cx1; ++cx) m = std::min(m, lowest_m[static_cast<size_t>(cy) * cells + cx]);
  }
  return std::isfinite(m) ? m : z0_m;
}

float GroundModel::At(float x, float y) const {
  if (cells == 0) return z0_m;
  const int cx = static_cast<int>(std::floor((x + range_m) / cell_m));
  const int cy = static_cast<int>(std::floor((y + range_m) / cell_m));
  if (cx < 0 || cy < 0 || cx >= cells || cy >= cells) return z0_m;
  return local_ground_m[static_cast<size_t>(cy) * cells + cx];
}

GroundModel RemoveGround(const Points& in, const GroundOptions& o, float range_m, Points* objects,
                         std::vector<int>* object_index) {
  GroundModel g;
  objects->clear();
  if (object_index != nullptr) object_index->clear();
  // z0: mode of the heights in a ring around the sensor (0.1 m bins, -8..+4 m).
  constexpr float kBin = 0.1f, kLow = -8.0f;
  constexpr int kBins = 120;
  int hist[kBins] = {0};
  const float rmin2 = o.mode_min_range_m * o.mode_min_range_m, rmax2 = o.mode_max_range_m * o.mode_max_range_m;
  for (const Eigen::Vector3f& p : in) {
    const float r2 = p.x() * p.x() + p.y() * p.y();
    if (r2 < rmin2 || r2 > rmax2) continue;
    const int b = FastFloor((p.z() - kLow) / kBin);
    if (b >= 0 && b < kBins) ++hist[b];
  }
  int lo = 0, hi = kBins - 1;
  if (o.expected_z0_m) {  // the rig's height: the mode near it, when any point is there
    const float z = static_cast<float>(*o.expected_z0_m);
    const int a = std::max(0, FastFloor((z - o.expected_window_m - kLow) / kBin));
    const int b = std::min(kBins - 1, FastFloor((z + o.expected_window_m - kLow) / kBin));
    int n = 0;
    for (int k = a; k <= b; ++k) n += hist[k];
    if (n > 0) lo = a, hi = b;
  }
  int best = lo;
  for (int b = lo + 1; b <= hi; ++b) {
    if (hist[b] > hist[best]) best = b;
  }
  g.z0_m = kLow + (best + 0.5f) * kBin;
  // Lowest point per cell.
  g.cell_m = o.cell_m;
  g.range_m = range_m;
  g.cells = static_cast<int>(std::ceil(2.0f * range_m / o.cell_m));
  const size_t n_cells = static_cast<size_t>(g.cells) * g.cells;
  constexpr float kNone = std::numeric_limits<float>::infinity();
  std::vector<float>& lowest = g.lowest_m;
  lowest.assign(n_cells, kNone);
  thread_local std::vector<int> cell_of_scratch;  // kept between calls (no page faults on every scan)
  std::vector<int>& cell_of = cell_of_scratch;
  cell_of.assign(in.size(), -1);
  const float inv_cell = 1.0f / o.cell_m;
  const float floor_z = g.z0_m - o.floor_m;
  for (size_t i = 0; i < in.size(); ++i) {
    const Eigen::Vector3f& p = in[i];
    const int cx = FastFloor((p.x() + range_m) * inv_cell), cy = FastFloor((p.y() + range_m) * inv_cell);
    if (cx < 0 || cy < 0 || cx >= g.cells || cy >= g.cells) continue;
    const int c = cy * g.cells + cx;
    cell_of[i] = c;
    // Below-ground noise is rare, so this branch is predictable; the
    // minimum itself is not a branch (whether a point lowers its cell is as
    // good as random, and a mispredicted branch per point costs more than
    // the comparison).
    if (p.z() < floor_z && p.z() < floor_z - o.slope * std::sqrt(p.x() * p.x() + p.y() * p.y())) continue;
    lowest[c] = std::min(lowest[c], p.z());
  }
  // Local ground: lowest of the 3x3 neighbourhood, capped by the slope bound.
  // The minimum is separable: along x into a row buffer, then along y.
  g.local_ground_m.assign(n_cells, g.z0_m);
  thread_local std::vector<float> along_x_scratch;
  std::vector<float>& along_x = along_x_scratch;
  along_x.resize(n_cells);
  const int cells = g.cells;
  for (int cy = 0; cy < cells; ++cy) {
    const float* row = lowest.data() + static_cast<size_t>(cy) * cells;
    float* out = along_x.data() + static_cast<size_t>(cy) * cells;
    for (int cx = 0; cx < cells; ++cx) {
      float m = row[cx];
      if (cx > 0) m = std::min(m, row[cx - 1]);
      if (cx + 1 < cells) m = std::min(m, row[cx + 1]);
      out[cx] = m;
    }
  }
  for (int cy = 0; cy < cells; ++cy) {
    for (int cx = 0; cx < cells; ++cx) {
      const size_t c = static_cast<size_t>(cy) * cells + cx;
      float m = along_x[c];
      if (cy > 0) m = std::min(m, along_x[c - cells]);
      if (cy + 1 < cells) m = std::min(m, along_x[c + cells]);
      const float px = (cx + 0.5f) * o.cell_m - range_m, py = (cy + 0.5f) * o.cell_m - range_m;
      const float cap = g.z0_m + o.rise_m + o.slope * std::sqrt(px * px + py * py);
      g.local_ground_m[c] = m == kNone ? g.z0_m : std::min(m, cap);
    }
  }
  objects->reserve(in.size());
  for (size_t i = 0; i < in.size(); ++i) {
    const float ground = cell_of[i] >= 0 ? g.local_ground_m[cell_of[i]] : g.z0_m;
    if (in[i].z() > ground + o.height_m) {
      objects->push_back(in[i]);
      if (object_index != nullptr) object_index->push_back(static_cast<int>(i));
    }
  }
  return g;
}

}  // namespace skygraph::perception
