#include "perception/bus_detector.h"

#include <algorithm>
#include <cmath>

namespace skygraph::perception {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// An edge in the shadow of something in front (or of the vehicle itself).
bool InShadow(Cut c) { return c == Cut::kOccluder || c == Cut::kCrop; }

// The point of the box's face nearer the sensor (the sensor at the origin),
// on its centre line along the length.
Eigen::Vector2d NearFacePoint(const OrientedBox& b, double face_min_width_m) {
  const Eigen::Vector2d c = b.center_m.head<2>(), v = b.WidthAxis();
  if (b.width_m < face_min_width_m) return c;
  return c + (-c.dot(v) >= 0 ? 0.5 : -0.5) * b.width_m * v;
}

// Two pieces of one face: b lies past a's +length end, in the same
// direction, with their faces nearer the sensor in line and a gap of at
// most max_gap_m between them. Returns the length of the two together
// along a's axis, or -1 when they are not in line.
double AlignedLength(const OrientedBox& a, const OrientedBox& b, const FaceMergeOptions& m, double face_min_width_m) {
  double dyaw = std::fmod(std::abs(a.yaw_rad - b.yaw_rad), kPi);
  dyaw = std::min(dyaw, kPi - dyaw);
  if (dyaw > m.max_yaw_deg * kDeg) return -1.0;
  const Eigen::Vector2d ua = a.LengthAxis(), va = a.WidthAxis();
  if (std::abs((NearFacePoint(b, face_min_width_m) - NearFacePoint(a, face_min_width_m)).dot(va)) > m.max_offset_m) {
    return -1.0;
  }
  double blo = 1e9, bhi = -1e9;
  for (const Eigen::Vector3d& c : b.Corners()) {
    const double t = (c.head<2>() - a.center_m.head<2>()).dot(ua);
    blo = std::min(blo, t);
    bhi = std::max(bhi, t);
  }
  const double hl = 0.5 * a.length_m;
  if (blo < 0.0) return -1.0;  // b on a's +u side only (each pair is tried both ways)
  const double gap = blo - hl;
  if (gap < -0.5 || gap > m.max_gap_m) return -1.0;
  return std::max(hl, bhi) + hl;
}

}  // namespace

std::string FaceMergeOptions::Validate() const {
  if (!(max_yaw_deg >= 0.0 && max_yaw_deg < 45.0)) return "face merge: max_yaw_deg must be in [0, 45)";
  if (!(max_offset_m >= 0.0 && max_gap_m >= 0.0)) return "face merge: max_offset_m and max_gap_m must be >= 0";
  if (!(face_band_m >= 0.0 && face_front_band_m >= 0.0 && face_min_length_m >= 0.0 && face_min_fraction >= 0.0 &&
        face_min_fraction <= 1.0 && face_upper_m >= 0.0)) {
    return "face merge: face_band_m, face_front_band_m, face_min_length_m, face_upper_m must be >= 0 and face_min_fraction in [0, 1]";
  }
  if (!(row_gap_m >= 0.0 && row_step_m >= 0.0 && row_min_length_m >= 0.0)) {
    return "face merge: row_gap_m, row_step_m and row_min_length_m must be >= 0";
  }
  return "";
}

std::string DetectorOptions::Validate() const {
  if (!lidar_model.empty() && FindSensorModel(lidar_model) == nullptr) {
    return "detector: unknown lidar_model '" + lidar_model + "' (" + SensorModelNames() + ")";
  }
  for (const std::string& v : {crop.Validate(), ground.Validate(), cluster.Validate(), box.Validate(),
                               visibility.Validate(), merge.Validate(), bus.Validate(), bus_size.Validate()}) {
    if (!v.empty()) return v;
  }
  if (!(voxel_m >= 0.0f)) return "detector: voxel_m must be >= 0";
  if (!(ground_margin_m >= 0.0f)) return "detector: ground_margin_m must be >= 0";
  if (!(box_ground_slope >= 0.0)) return "detector: box_ground_slope must be >= 0";
  return "";
}

int DetectionResult::NumBuses() const {
  int n = 0;
  for (const Detection& d : detections) n += d.bus ? 1 : 0;
  return n;
}

int DetectionResult::NumPossible() const {
  int n = 0;
  for (const Detection& d : detections) n += d.possible ? 1 : 0;
  return n;
}

BusDetector::BusDetector(const DetectorOptions& options)
    : options_(options),
      sensor_(options.lidar_model.empty() || FindSensorModel(options.lidar_model) == nullptr
                  ? &DefaultSensorModel()
                  : FindSensorModel(options.lidar_model)),
      crop_(options.crop),
      image_(*sensor_, options.visibility.column_deg) {
  if (!crop_.blind_radius_m) crop_.blind_radius_m = static_cast<float>(sensor_->blind_radius_m);
  // On the top beam: above halfway between the two highest beams (OnTopBeam).
  const int n = sensor_->beams();
  const double e = n > 1 ? 0.5 * (sensor_->beam_elevation_rad[n - 1] + sensor_->beam_elevation_rad[n - 2])
                         : sensor_->highest_rad();
  const double t = std::tan(e);
  top_beam_t2_ = t * std::abs(t);
}

DetectionResult BusDetector::Detect(const Points& scan) { return Detect(scan, scan, {}); }

Detection BusDetector::Measure(const std::vector<int>& c, const GroundModel& ground) const {
  Detection d;
  d.box = FitOrientedBox(objects_, c, options_.box);  // eq. (1)
  d.points = static_cast<int>(c.size());
  // Ground under the box: the lowest point around its footprint (the box hides the road under itself).
  float x0 = 1e9f, x1 = -1e9f, y0 = 1e9f, y1 = -1e9f;
  const std::vector<Eigen::Vector3d> corners = d.box.Corners();
  for (int k = 0; k < 4; ++k) {
    x0 = std::min(x0, static_cast<float>(corners[k].x()));
    x1 = std::max(x1, static_cast<float>(corners[k].x()));
    y0 = std::min(y0, static_cast<float>(corners[k].y()));
    y1 = std::max(y1, static_cast<float>(corners[k].y()));
  }
  const float margin = options_.ground_margin_m;
  // When no road is seen there (a bus beside the car: roof and bus hide it all), the
  // scan's ground z0 raised by at most box_ground_slope per metre of range bounds it.
  const double range_m = d.box.center_m.head<2>().norm();
  d.ground_z_m = std::min({static_cast<double>(ground.At(static_cast<float>(d.box.center_m.x()),
                                                         static_cast<float>(d.box.center_m.y()))),
                           static_cast<double>(ground.LowestIn(x0 - margin, x1 + margin, y0 - margin, y1 + margin)),
                           ground.z0_m + options_.box_ground_slope * range_m});
  return d;
}

bool BusDetector::Screened(const Detection& d, const std::vector<int>& cluster, const Points& raw) const {
  const BusClassOptions& o = options_.bus;
  const double tol = o.size_tolerance_m;
  if (d.points < 10 || d.box.width_m > o.max_width_m + tol || d.box.length_m > o.max_length_m + tol) return false;
  if (d.box.length_m < options_.visibility.min_piece_length_m) return false;
  const double top = d.box.TopZ() - d.ground_z_m, bottom = d.box.BottomZ() - d.ground_z_m;
  if (top > o.max_height_m + tol || bottom > options_.visibility.max_hidden_bottom_m) return false;
  if (top >= o.min_height_m - tol) return true;
  // Too low to be a bus unless the top beam cuts it: any return on the top beam.
  for (int i : cluster) {
    if (OnTopBeam(raw[object_index_[i]])) return true;
  }
  return false;
}

bool BusDetector::OnTopBeam(const Eigen::Vector3f& p) const {
  return static_cast<double>(p.z()) * std::abs(p.z()) >= top_beam_t2_ * (p.x() * p.x() + p.y() * p.y());
}

bool BusDetector::SplitRow(std::vector<int>* cluster, const Detection& d, const Points& raw,
                           const std::vector<uint16_t>& ring, std::vector<int>* rest) const {
  const FaceMergeOptions& m = options_.merge;
  // Only a row that a bus could be part of: at most a bus wide, two long, as high as one.
  const BusClassOptions& o = options_.bus;
  if (m.row_gap_m <= 0.0 || d.box.length_m < m.row_min_length_m || cluster->size() < 40 ||
      d.box.width_m > o.max_width_m + o.size_tolerance_m || d.box.length_m > 2.0 * o.max_length_m ||
      d.box.TopZ() - d.ground_z_m < o.min_height_m - o.size_tolerance_m) {
    return false;
  }
  // Bins along the box's length: points, highest point above the ground, and
  // whether that point is on the top beam (the object may go on above it).
  constexpr double kBin = 0.05;
  constexpr int kMinSide = 20;
  const Eigen::Vector2d u = d.box.LengthAxis();
  const double u0 = u.dot(d.box.center_m.head<2>()) - 0.5 * d.box.length_m;
  const int bins = static_cast<int>(std::ceil(d.box.length_m / kBin)) + 1;
  struct Bin {
    int n = 0;
    double top = -std::numeric_limits<double>::infinity();
    bool top_beam = false;
  };
  std::vector<Bin> bin(static_cast<size_t>(bins));
  const int top = sensor_->beams() - 1;
  const auto bin_of = [&](int i) {
    const Eigen::Vector3f& q = objects_[i];
    return std::clamp(static_cast<int>((u.dot(Eigen::Vector2d(q.x(), q.y())) - u0) / kBin), 0, bins - 1);
  };
  for (int i : *cluster) {
    Bin& b = bin[static_cast<size_t>(bin_of(i))];
    ++b.n;
    const double z = objects_[i].z() - d.ground_z_m;
    if (z <= b.top) continue;
    b.top = z;
    const int k = object_index_[i];
    b.top_beam = ring.empty() ? OnTopBeam(raw[k]) : ring[k] >= top;
  }
  // The top of each side of every bin boundary: prefix (left) and suffix (right).
  std::vector<Bin> left(static_cast<size_t>(bins)), right(static_cast<size_t>(bins));
  for (int k = 0; k < bins; ++k) {
    Bin l = k > 0 ? left[k - 1] : Bin();
    l.n += bin[k].n;
    if (bin[k].n > 0 && bin[k].top > l.top) l.top = bin[k].top, l.top_beam = bin[k].top_beam;
    left[k] = l;
  }
  for (int k = bins - 1; k >= 0; --k) {
    Bin r = k + 1 < bins ? right[k + 1] : Bin();
    r.n += bin[k].n;
    if (bin[k].n > 0 && bin[k].top > r.top) r.top = bin[k].top, r.top_beam = bin[k].top_beam;
    right[k] = r;
  }
  // Gaps: runs of empty bins spanning at least row_gap_m between points (one bin of slack).
  const int min_empty = std::max(1, static_cast<int>(std::floor(m.row_gap_m / kBin)) - 1);
  int best = -1;
  double best_step = 0.0;
  for (int k = 1; k < bins;) {
    if (bin[k].n > 0 || bin[k - 1].n == 0) {
      ++k;
      continue;
    }
    int e = k;
    while (e < bins && bin[e].n == 0) ++e;
    if (e < bins && e - k >= min_empty && left[k - 1].n >= kMinSide && right[e].n >= kMinSide) {
      // The lower side's top must be measured (not on the top beam).
      const Bin& l = left[k - 1];
      const Bin& r = right[e];
      const double step = l.top < r.top ? (l.top_beam ? 0.0 : r.top - l.top) : (r.top_beam ? 0.0 : l.top - r.top);
      if (step >= m.row_step_m && step > best_step) {
        best_step = step;
        best = k;
      }
    }
    k = e;
  }
  if (best < 0) return false;
  std::vector<int> all;
  all.swap(*cluster);
  rest->clear();
  for (int i : all) (bin_of(i) < best ? cluster : rest)->push_back(i);
  return true;
}

bool BusDetector::TrimToFace(std::vector<int>* cluster, const Detection& d) const {
  const FaceMergeOptions& m = options_.merge;
  if (m.face_band_m <= 0.0 || d.box.length_m < m.face_min_length_m || d.box.width_m <= m.face_band_m ||
      d.box.width_m > 3.0 * options_.bus.max_width_m) {
    return false;
  }
  const Eigen::Vector2d c = d.box.center_m.head<2>(), u = d.box.LengthAxis(), v = d.box.WidthAxis();
  if (std::abs(c.dot(u)) > 0.5 * d.box.length_m) return false;  // not a side view: an end face may be seen
  // The face: the most populated 0.1 m band across the box, over the points
  // above face_upper_m (above a car or a person in front), or all of them.
  constexpr double kBin = 0.1;
  constexpr int kMinUpper = 30;
  const int bins = static_cast<int>(std::ceil(d.box.width_m / kBin)) + 1;
  std::vector<int> count(static_cast<size_t>(bins), 0), upper_count(static_cast<size_t>(bins), 0);
  const double v0 = (c - 0.5 * d.box.width_m * v).dot(v);
  const double upper_z = d.ground_z_m + m.face_upper_m;
  int upper = 0;
  for (int i : *cluster) {
    const int b = static_cast<int>((objects_[i].head<2>().cast<double>().dot(v) - v0) / kBin);
    const size_t k = static_cast<size_t>(std::clamp(b, 0, bins - 1));
    ++count[k];
    if (m.face_upper_m > 0.0 && objects_[i].z() >= upper_z) ++upper_count[k], ++upper;
  }
  const bool by_upper = upper >= kMinUpper;
  const std::vector<int>& counted = by_upper ? upper_count : count;
  const int mode = static_cast<int>(std::max_element(counted.begin(), counted.end()) - counted.begin());
  const double face = v0 + (mode + 0.5) * kBin;
  std::vector<int> kept;
  int kept_counted = 0;
  // Towards the sensor (at v = 0) the band ends at face_front_band_m: the face is the bus's near side.
  const double toward = face > 0.0 ? -1.0 : 1.0;
  for (int i : *cluster) {
    const double dv = objects_[i].head<2>().cast<double>().dot(v) - face;
    if (std::abs(dv) > (dv * toward > 0.0 ? std::min(m.face_front_band_m, m.face_band_m) : m.face_band_m)) continue;
    kept.push_back(i);
    kept_counted += !by_upper || objects_[i].z() >= upper_z;
  }
  const int total = by_upper ? upper : static_cast<int>(cluster->size());
  if (kept.size() == cluster->size() || kept_counted < m.face_min_fraction * static_cast<double>(total)) return false;
  *cluster = std::move(kept);
  return true;
}

bool BusDetector::CouldBeBusAlone(const Detection& d) const {
  const BusClassOptions& o = options_.bus;
  const double tol = o.size_tolerance_m;
  double shortest = std::min(o.cut_min_length_m > 0.0 ? o.cut_min_length_m : o.min_length_m, o.min_length_m);
  if (o.possible_min_length_m > 0.0) shortest = std::min(shortest, o.possible_min_length_m);
  if (d.box.length_m >= shortest - tol) return true;
  return o.tall_min_height_m > 0.0 && d.box.TopZ() - d.ground_z_m >= o.tall_min_height_m &&
         std::max(d.box.length_m, d.box.width_m) >= o.tall_min_width_m - tol;
}

void BusDetector::Analyse(const std::vector<int>& cluster, const CropOptions& crop, Detection* d) {
  raw_scratch_.clear();
  for (int i : cluster) raw_scratch_.push_back(object_index_[i]);
  d->view = AnalyseCluster(sensor_scan_, image_, *sensor_, raw_scratch_, d->box, d->ground_z_m, crop,
                           options_.visibility);
}

void BusDetector::Classify(Detection* d, const std::vector<int>& cluster) const {
  // Extent along the box's two axes of its points 0.3-1.5 m above the ground
  // (the end-on rule; measured only when that rule is reached).
  const auto band = [&] {
    const Eigen::Vector2d u = d->box.LengthAxis(), v = d->box.WidthAxis();
    double ulo = 1e9, uhi = -1e9, vlo = 1e9, vhi = -1e9;
    for (const int i : cluster) {
      const Eigen::Vector3f& p = objects_[i];
      const double h = p.z() - d->ground_z_m;
      if (h < 0.3 || h > 1.5) continue;
      const Eigen::Vector2d q(p.x(), p.y());
      ulo = std::min(ulo, u.dot(q));
      uhi = std::max(uhi, u.dot(q));
      vlo = std::min(vlo, v.dot(q));
      vhi = std::max(vhi, v.dot(q));
    }
    return std::make_pair(uhi >= ulo ? uhi - ulo : -1.0, vhi >= vlo ? vhi - vlo : -1.0);
  };
  const BusDecision decision = ClassifyBus(d->box, d->points, d->ground_z_m, d->view, options_.bus, band);  // eq. (2)-(3)
  d->bus = decision.bus();
  d->possible = decision.possible;
  d->evidence = decision.evidence;
  d->why_not_bus = decision.why_not;
  if (!d->bus && !d->possible) return;
  CutExtents cut;
  cut.end_min = d->view.end_min != Cut::kNone;
  cut.end_max = d->view.end_max != Cut::kNone;
  cut.top = d->view.top == Cut::kTopBeam || !d->view.analysed;
  cut.top_gap_m = d->view.top_gap_m;
  cut.top_z_m = d->view.TopZ(d->box);
  cut.end_face = decision.end_face;
  if (!d->view.analysed) cut.end_min = cut.end_max = true;
  d->extended = ExtendBox(d->box, options_.bus_size, Eigen::Vector3d::Zero(), d->ground_z_m, cut);  // Fig. 2
}

void BusDetector::JoinFaces(const GroundModel& ground, const CropOptions& crop, std::vector<std::vector<int>>* members,
                            DetectionResult* r) {
  const FaceMergeOptions& m = options_.merge;
  const double fmin = options_.visibility.face_min_width_m;
  const double tol = options_.bus.size_tolerance_m;
  std::vector<int> alive;
  for (size_t i = 0; i < members->size(); ++i) {
    if (!(*members)[i].empty()) alive.push_back(static_cast<int>(i));
  }
  std::vector<Detection> joined(members->size());
  std::vector<bool> is_joined(members->size(), false);
  const auto det = [&](int i) -> const Detection& { return is_joined[i] ? joined[i] : r->detections[i]; };
  bool merged = true;
  while (merged) {
    merged = false;
    for (size_t ia = 0; ia < alive.size() && !merged; ++ia) {
      for (size_t ib = 0; ib < alive.size() && !merged; ++ib) {
        if (ia == ib) continue;
        const int a = alive[ia], b = alive[ib];
        const Detection &da = det(a), &db = det(b);
        const double joined_length = AlignedLength(da.box, db.box, m, fmin);
        if (joined_length < 0.0 || joined_length > options_.bus.max_length_m + tol) continue;
        // The edges facing each other are cut by what stands in the gap.
        const Eigen::Vector2d ub = db.box.LengthAxis();
        const bool b_faces_min = (da.box.center_m - db.box.center_m).head<2>().dot(ub) < 0.0;
        if (!InShadow(da.view.end_max) || !InShadow(b_faces_min ? db.view.end_min : db.view.end_max)) continue;
        const SeenSize sa = SizeFromView(da.box, da.ground_z_m, da.view, options_.bus);
        const SeenSize sb = SizeFromView(db.box, db.ground_z_m, db.view, options_.bus);
        if (!sa.top_m.Meets(sb.top_m.lo, sb.top_m.hi)) continue;
        std::vector<int>& ma = (*members)[a];
        ma.insert(ma.end(), (*members)[b].begin(), (*members)[b].end());
        (*members)[b].clear();
        std::vector<int> points;
        for (int k : ma) points.insert(points.end(), clusters_[k].begin(), clusters_[k].end());
        std::sort(points.begin(), points.end());
        Detection d = Measure(points, ground);
        Analyse(points, crop, &d);
        d.parts = ma;
        joined[a] = std::move(d);
        is_joined[a] = true;
        alive.erase(alive.begin() + static_cast<long>(ib));
        merged = true;
      }
    }
  }
  for (int a : alive) {
    if (!is_joined[a]) continue;
    Detection d = std::move(joined[a]);
    std::sort(d.parts.begin(), d.parts.end());
    std::vector<int> points;
    for (int k : d.parts) points.insert(points.end(), clusters_[k].begin(), clusters_[k].end());
    const std::string name = "part of face " + std::to_string(r->detections.size());
    for (int k : d.parts) r->detections[k].why_not_bus = name;
    r->detections.push_back(std::move(d));
  }
}

void BusDetector::ContinuePastShadows(DetectionResult* r) const {
  const double fmin = options_.visibility.face_min_width_m;
  for (Detection& d : r->detections) {
    if (!d.view.analysed || d.why_not_bus.rfind("part of face", 0) == 0) continue;
    const SeenSize sd = SizeFromView(d.box, d.ground_z_m, d.view, options_.bus);
    for (int side : {-1, 1}) {
      if (!InShadow(side > 0 ? d.view.end_max : d.view.end_min)) continue;
      OrientedBox a = d.box;
      if (side < 0) a.yaw_rad += kPi;  // look past the -length end
      for (size_t k = 0; k < clusters_.size(); ++k) {
        const Detection& o = r->detections[k];
        if (&o == &d || o.box.length_m < options_.visibility.min_piece_length_m ||
            std::find(d.parts.begin(), d.parts.end(), static_cast<int>(k)) != d.parts.end()) {
          continue;
        }
        const double l = AlignedLength(a, o.box, options_.merge, fmin);
        if (l < 0.0) continue;
        const SeenSize so = SizeFromView(o.box, o.ground_z_m, o.view, options_.bus);
        if (sd.top_m.Meets(so.top_m.lo, so.top_m.hi)) d.view.continued_length_m = std::max(d.view.continued_length_m, l);
      }
    }
  }
}

DetectionResult BusDetector::Detect(const Points& scan, const Points& raw, const std::vector<uint16_t>& ring,
                                    const std::vector<float>& time_s) {
  DetectionResult r;
  r.input_points = scan.size();
  Crop(scan, crop_, &cropped_, &cropped_index_);
  r.cropped_points = cropped_.size();
  const Points* ground_input = &cropped_;
  if (options_.voxel_m > 0.0f) {
    VoxelDownsample(cropped_, options_.voxel_m, &voxels_, &voxel_index_);
    for (int& i : voxel_index_) i = cropped_index_[i];
    ground_input = &voxels_;
  }
  const GroundModel ground =
      RemoveGround(*ground_input, options_.ground, options_.crop.max_range_m, &objects_, &object_index_);
  const std::vector<int>& input_index = options_.voxel_m > 0.0f ? voxel_index_ : cropped_index_;
  for (int& i : object_index_) i = input_index[i];
  r.ground_z0_m = ground.z0_m;
  r.object_points = objects_.size();
  clusters_ = EuclideanClusters(objects_, options_.cluster, options_.cluster_method);  // Algorithm 1
  r.detections.reserve(clusters_.size());
  for (const std::vector<int>& c : clusters_) r.detections.push_back(Measure(c, ground));
  // Vehicles in a row: each side of a split is a cluster of its own (the
  // second appended, and looked at again).
  for (size_t i = 0; i < clusters_.size(); ++i) {
    std::vector<int> rest;
    if (!SplitRow(&clusters_[i], r.detections[i], raw, ring, &rest)) continue;
    r.detections[i] = Measure(clusters_[i], ground);
    r.detections.push_back(Measure(rest, ground));
    clusters_.push_back(std::move(rest));
  }

  // What the sensor cannot see of the bus-like clusters (visibility.h).
  // Candidates: clusters that could be a bus alone, and pieces in line with
  // another one that could make a bus together.
  std::vector<std::vector<int>> members(clusters_.size());
  std::vector<int> screened;
  for (size_t i = 0; i < clusters_.size(); ++i) {
    if (TrimToFace(&clusters_[i], r.detections[i])) r.detections[i] = Measure(clusters_[i], ground);
    if (!Screened(r.detections[i], clusters_[i], raw)) continue;
    screened.push_back(static_cast<int>(i));
    if (CouldBeBusAlone(r.detections[i])) members[i] = {static_cast<int>(i)};
  }
  const double min_joined = std::min(options_.bus.cut_min_length_m > 0.0 ? options_.bus.cut_min_length_m
                                                                          : options_.bus.min_length_m,
                                     options_.bus.min_length_m) - options_.bus.size_tolerance_m;
  for (int a : screened) {
    for (int b : screened) {
      if (a == b || (!members[a].empty() && !members[b].empty())) continue;
      const double l = AlignedLength(r.detections[a].box, r.detections[b].box, options_.merge,
                                     options_.visibility.face_min_width_m);
      if (l < min_joined || l > options_.bus.max_length_m + options_.bus.size_tolerance_m) continue;
      members[a] = {a};
      members[b] = {b};
    }
  }
  r.analysed = static_cast<int>(std::count_if(members.begin(), members.end(), [](const auto& m) { return !m.empty(); }));
  if (r.analysed > 0) {
    sensor_scan_.raw = &raw;
    sensor_scan_.ring = &ring;
    sensor_scan_.cropped_frame = &scan;
    sensor_scan_.crop = &crop_;
    sensor_scan_.kind.assign(raw.size(), SensorScan::kOther);
    for (int i : options_.voxel_m > 0.0f ? voxel_index_ : cropped_index_) sensor_scan_.kind[i] = SensorScan::kGround;
    for (int i : object_index_) sensor_scan_.kind[i] = SensorScan::kObject;
    const VisibilityOptions& vo = options_.visibility;
    std::vector<float> limit(static_cast<size_t>(std::lround(360.0 / vo.column_deg)), 0.0f);
    const double col_rad = 2.0 * kPi / static_cast<double>(limit.size());
    for (size_t i = 0; i < members.size(); ++i) {
      if (members[i].empty()) continue;
      const Detection& d = r.detections[i];
      const double range = std::max(0.5, d.box.center_m.head<2>().norm() - 0.5 * d.box.length_m);
      const double look = std::max(vo.look_deg * kDeg, vo.look_m / range);
      image_.Want(d.box, static_cast<int>(std::ceil(look / col_rad)) + 2,
                  static_cast<float>(vo.occluder_margin_m + vo.continuation_m + 1.0), &limit);
    }
    image_.Build(&sensor_scan_, limit);
    for (size_t i = 0; i < members.size(); ++i) {
      if (!members[i].empty()) Analyse(clusters_[i], crop_, &r.detections[i]);
    }
    JoinFaces(ground, crop_, &members, &r);
    ContinuePastShadows(&r);
  }
  for (size_t i = 0; i < r.detections.size(); ++i) {
    Detection& d = r.detections[i];
    if (d.why_not_bus.rfind("part of face", 0) == 0) continue;
    if (i < clusters_.size()) {
      Classify(&d, clusters_[i]);
      continue;
    }
    std::vector<int> points;  // a joined face
    for (int k : d.parts) points.insert(points.end(), clusters_[k].begin(), clusters_[k].end());
    Classify(&d, points);
  }
  if (!time_s.empty()) {
    for (size_t i = 0; i < r.detections.size(); ++i) {
      Detection& d = r.detections[i];
      if (!d.bus && !d.possible) continue;
      double sum = 0.0;
      size_t n = 0;
      const auto add = [&](const std::vector<int>& cluster) {
        for (int k : cluster) sum += time_s[object_index_[k]];
        n += cluster.size();
      };
      if (i < clusters_.size()) add(clusters_[i]);
      for (int k : d.parts) add(clusters_[k]);
      d.time_s = n > 0 ? sum / static_cast<double>(n) : 0.0;
    }
  }
  return r;
}

}  // namespace skygraph::perception
