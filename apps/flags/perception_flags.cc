#include "apps/flags/perception_flags.h"

#include "core/file_util.h"

namespace skygraph::flags {

using perception::BoxFitOptions;
using perception::BusClassOptions;
using perception::BusSize;
using perception::ClusterOptions;
using perception::CropOptions;
using perception::DetectorOptions;
using perception::GroundOptions;
using perception::LosOptions;
using perception::PaperNlosOptions;
using perception::FaceMergeOptions;
using perception::TrackerOptions;
using perception::VisibilityOptions;

const FlagGroup<CropOptions>& CropFlags() {
  using C = CropOptions;
  static const FlagGroup<C> group(
      "perception", "perception: crop (perception/segmentation.h CropOptions)",
      {
          Custom<C, std::string>(
              "ego_box_m",
              "override rig.flags: the car's own returns, xmin,ymin,zmin,xmax,ymax,zmax in the LiDAR frame, metres "
              "(\"\": the log's --ego_box_m, none when it has none)",
              [](const C& o) {
                std::string text;
                for (int i = 0; o.ego_box && i < 6; ++i) {
                  text += (i ? "," : "") + FormatNumber(i < 3 ? o.ego_box->min_m[i] : o.ego_box->max_m[i - 3]);
                }
                return text;
              },
              [](const std::string& text, C* o) {
                if (text.empty()) {
                  o->ego_box.reset();
                  return Status::Ok();
                }
                auto box = ParseNumberList("ego_box_m", text, 6);
                if (!box.ok()) return box.status();
                perception::AxisBox b;
                for (int i = 0; i < 3; ++i) {
                  b.min_m[i] = static_cast<float>(box.value()[i]);
                  b.max_m[i] = static_cast<float>(box.value()[i + 3]);
                }
                o->ego_box = b;
                return Status::Ok();
              }),
          Custom<C, std::string>(
              "lidar_blind_radius_m",
              "points nearer the sensor (3D range) are dropped, metres (\"\": the sensor model's blind radius)",
              [](const C& o) { return o.blind_radius_m ? FormatNumber(*o.blind_radius_m) : std::string(); },
              [](const std::string& text, C* o) {
                if (text.empty()) {
                  o->blind_radius_m.reset();
                  return Status::Ok();
                }
                auto r = ParseNumberList("lidar_blind_radius_m", text, 1);
                if (!r.ok()) return r.status();
                o->blind_radius_m = static_cast<float>(r.value()[0]);
                return Status::Ok();
              }),
          Field("max_range_m", "points farther (horizontally) are dropped, metres", &C::max_range_m),
          Field("crop_min_z_m", "points lower in the LiDAR frame are dropped (noise, reflections), metres", &C::min_z_m),
          Field("crop_max_z_m", "points higher in the LiDAR frame are dropped, metres", &C::max_z_m),
      });
  return group;
}

const FlagGroup<GroundOptions>& GroundFlags() {
  using G = GroundOptions;
  static const FlagGroup<G> group(
      "perception", "perception: ground removal (perception/segmentation.h GroundOptions)",
      {
          Field("ground_cell_m", "ground grid cell, metres", &G::cell_m),
          Field("ground_height_m", "points this close above the local ground are ground, metres", &G::height_m),
          Field("ground_slope", "the local ground rises at most this times the range above the scan's z0",
                &G::slope),
          Field("ground_rise_m", "... plus this, metres", &G::rise_m),
          Field("ground_floor_m", "points this far (+ slope * range) below z0 are noise for the ground grid, metres",
                &G::floor_m),
          Numbers<G, float>("ground_mode_range_m",
                            "min,max horizontal distance of the points whose height histogram gives z0, metres",
                            {&G::mode_min_range_m, &G::mode_max_range_m}),
          Optional("ground_expected_z0_m",
                   "the ground's height in the LiDAR frame: z0 is the histogram's mode near it, metres (\"\": minus "
                   "the log's --lidar_height_m, none without one)",
                   &G::expected_z0_m),
          Field("ground_expected_window_m",
                "... within this much of it (the whole histogram when no point lies there), metres",
                &G::expected_window_m),
      });
  return group;
}

const FlagGroup<ClusterOptions>& ClusterFlags() {
  using C = ClusterOptions;
  static const FlagGroup<C> group(
      "perception", "perception: Euclidean clustering, Algorithm 1 (perception/clustering.h ClusterOptions)",
      {
          Field("cluster_tolerance_m", "Algorithm 1 search radius, metres", &C::tolerance_m),
          Field("min_cluster_points", "smallest cluster kept, points", &C::min_points),
          Field("max_cluster_points", "largest cluster kept, points", &C::max_points),
      });
  return group;
}

const FlagGroup<BoxFitOptions>& BoxFitFlags() {
  using B = BoxFitOptions;
  static const FlagGroup<B> group(
      "perception", "perception: oriented box, eq. (1) (perception/oriented_box.h BoxFitOptions)",
      {
          Field("box_coarse_step_deg", "yaw search step, degrees", &B::coarse_step_deg),
          Field("box_fine_step_deg", "smallest yaw step of the refinement, degrees", &B::fine_step_deg),
          Field("box_grid_m", "points thinned to one per 2D cell of this size before the yaw search, metres",
                &B::grid_m),
          Field("box_min_distance_m", "d0 of the closeness criterion, metres", &B::min_distance_m),
      });
  return group;
}

const FlagGroup<BusClassOptions>& BusClassFlags() {
  using B = BusClassOptions;
  static const FlagGroup<B> group(
      "perception", "perception: bus classification, eq. (2)-(3) (perception/bus_classifier.h BusClassOptions)",
      {
          Numbers<B, double>("bus_length_range_m", "accepted length (an interval when an end is cut), min,max metres",
                             {&B::min_length_m, &B::max_length_m}),
          Numbers<B, double>("bus_width_range_m", "accepted measured width, min,max metres",
                             {&B::min_width_m, &B::max_width_m}),
          Numbers<B, double>("bus_height_range_m", "accepted top above the ground (an interval when cut), min,max metres",
                             {&B::min_height_m, &B::max_height_m}),
          Field("bus_max_bottom_m", "a bus's lowest point is at most this above the local ground, metres",
                &B::max_bottom_above_ground_m),
          Field("bus_min_points", "fewer points cannot give a reliable size", &B::min_points),
          Field("bus_min_seen_height_m", "a thinner band (one beam of something far) gives no size, metres",
                &B::min_seen_height_m),
          Field("bus_size_tolerance_m", "a measured extent is its value within this, metres", &B::size_tolerance_m),
          Field("bus_cut_min_length_m",
                "cut side: a face with one end cut by an occluder, the crop or the range is a bus from this seen "
                "length, metres (0: off)",
                &B::cut_min_length_m),
          Field("bus_possible_min_length_m",
                "possible bus: a shorter face with one end cut and its top cut is kept apart from this seen length "
                "(a truck could look the same); its satellites are NLOS only with a weak C/N0, metres (0: off)",
                &B::possible_min_length_m),
          Field("bus_possible_near_face",
                "possible bus also when the face is so near that the lowest beam cuts its bottom (no ray passes under "
                "it to show the road)",
                &B::possible_near_face),
          Field("bus_tall_min_height_m",
                "end-on or occluded bus: a shorter box is a bus when its measured height reaches this, metres "
                "(0: off)",
                &B::tall_min_height_m),
          Field("bus_tall_min_width_m", "end-on rule: its width at least this (at most the width range's max), metres",
                &B::tall_min_width_m),
          Field("bus_tall_min_length_m", "end-on rule: its length at least this, metres", &B::tall_min_length_m),
          Field("bus_tall_min_band_fill", "end-on rule: its 0.3-1.5 m band spans at least this fraction of its width",
                &B::tall_min_band_fill),
          Field("bus_tall_face_edges_seen",
                "end-on rule: the face across the view is measured at both edges (none cut: a facade seen between "
                "the vehicle's body and the next block may be wider than a bus)",
                &B::tall_face_edges_seen),
      });
  return group;
}

const FlagGroup<BusSize>& BusSizeFlags() {
  static const FlagGroup<BusSize> group(
      "perception", "perception: bus extension, Fig. 2 (perception/oriented_box.h BusSize)",
      {
          Numbers<BusSize, double>("bus_size_m",
                                   "real bus size for the extension (Hong Kong double-decker): length,width,height, "
                                   "metres",
                                   {&BusSize::length_m, &BusSize::width_m, &BusSize::height_m}),
      });
  return group;
}

const FlagGroup<DetectorOptions>& DetectorFlags() {
  using D = DetectorOptions;
  static const FlagGroup<D> group(
      "perception", "perception: detector (perception/bus_detector.h DetectorOptions)",
      {
          Field("lidar_model",
                "override rig.flags: sensor model for the blind radius and the beams (HDL-32E, VLP-32C, VLP-16, "
                "HDL-64E; \"\": the log's --lidar_model, else HDL-32E)",
                &D::lidar_model),
          Choice("cluster_method", "clusterer: grid (ours) or pcl (pcl::EuclideanClusterExtraction)",
                 perception::ClusterMethodName, {perception::ClusterMethod::kGrid, perception::ClusterMethod::kPcl},
                 &D::cluster_method),
          Field("voxel_m", "voxel grid edge before ground removal, metres (0: off)", &D::voxel_m),
          Field("box_ground_margin_m",
                "the ground under a box is the lowest point within this of its footprint, metres", &D::ground_margin_m),
          Field("box_ground_slope", "... and at most the scan's z0 + this * range (road grade)", &D::box_ground_slope),
      });
  return group;
}

const FlagGroup<VisibilityOptions>& VisibilityFlags() {
  using V = VisibilityOptions;
  static const FlagGroup<V> group(
      "perception", "perception: what is seen and what is cut, Fig. 2 (perception/visibility.h VisibilityOptions)",
      {
          Field("vis_column_deg", "azimuth bin of the range image, degrees", &V::column_deg),
          Field("vis_look_deg", "an occluder is looked for at least this far past an edge, degrees", &V::look_deg),
          Field("vis_look_m", "... or this far at the edge's range, whichever is wider, metres", &V::look_m),
          Field("vis_occluder_margin_m", "a return this much nearer than an edge is in front of it, metres",
                &V::occluder_margin_m),
          Field("vis_continuation_m", "a return this close to the face's line past an edge continues the face, metres",
                &V::continuation_m),
          Field("vis_edge_tolerance_m", "beams whose extreme is within this of the silhouette edge define it, metres",
                &V::edge_tolerance_m),
          Field("vis_min_cut_fraction", "an edge (or the bottom) is cut when at least this fraction of its beams is",
                &V::min_cut_fraction),
          Field("vis_blind_min_beams",
                "an end that looks seen is cut by an occluder within the blind radius when, in the two columns past "
                "it, at least this many beams below the cluster that return just inside the edge return nothing "
                "(0: off)",
                &V::blind_min_beams),
          Field("vis_top_continuation",
                "the face goes on above a cluster's top when the beams over it return on the same face: the top is "
                "then the face's (a far wall split into bands of one or two beams)",
                &V::top_continuation),
          Field("vis_face_min_width_m", "a cluster at least this wide shows an end face (its width measured), metres",
                &V::face_min_width_m),
          Field("vis_ground_cut_m", "a bottom this close above the ground is cut by the ground removal, metres",
                &V::ground_cut_m),
          Field("vis_under_margin_m", "open under: the road seen this far behind the face (closed: this close), metres",
                &V::under_margin_m),
          Field("vis_under_beams", "... in one of this many beams below a column's lowest return", &V::under_beams),
          Field("vis_under_min_columns", "... in at least this many columns (fewer checked: unknown)",
                &V::under_min_columns),
          Field("vis_under_min_fraction", "... and this fraction of them, else closed under", &V::under_min_fraction),
          Field("vis_min_piece_length_m", "shorter clusters are not analysed, metres", &V::min_piece_length_m),
          Field("vis_max_hidden_bottom_m", "clusters whose bottom is higher above the ground are not analysed, metres",
                &V::max_hidden_bottom_m),
      });
  return group;
}

const FlagGroup<FaceMergeOptions>& FaceMergeFlags() {
  using F = FaceMergeOptions;
  static const FlagGroup<F> group(
      "perception", "perception: a face split by an occluder's shadow (perception/bus_detector.h FaceMergeOptions)",
      {
          Field("merge_max_yaw_deg", "the pieces' directions differ by at most this, degrees", &F::max_yaw_deg),
          Field("merge_max_offset_m", "their near faces are at most this apart across, metres", &F::max_offset_m),
          Field("merge_max_gap_m", "the gap between them along the face is at most this, metres", &F::max_gap_m),
          Field("row_gap_m",
                "vehicles in a row in one cluster: split it at a gap along its length of at least this, metres "
                "(0: off) ...",
                &F::row_gap_m),
          Field("row_step_m", "... where the top measured on one side is at least this below the other side's, metres",
                &F::row_step_m),
          Field("row_min_length_m", "... for clusters at least this long, metres", &F::row_min_length_m),
          Field("face_band_m", "a side face with clutter in front: its points within this of its band, metres (0: off)",
                &F::face_band_m),
          Field("face_front_band_m",
                "... and no more than this in front of it (towards the sensor: the face is the bus's near side), metres",
                &F::face_front_band_m),
          Field("face_min_length_m", "... for clusters at least this long, metres", &F::face_min_length_m),
          Field("face_min_fraction", "... holding at least this fraction of the points", &F::face_min_fraction),
          Field("face_upper_m", "... the band found among the points this high above the ground (above a car or a "
                "person in front), metres (0: all points)", &F::face_upper_m),
      });
  return group;
}

const FlagGroup<TrackerOptions>& TrackerFlags() {
  using T = TrackerOptions;
  static const FlagGroup<T> group(
      "perception", "perception: bus tracker over scans (perception/tracker.h TrackerOptions)",
      {
          Field("track_gate_m", "a detection this close to a predicted centre can update the track, metres",
                &T::gate_m),
          Field("track_max_unseen_s", "a track no ray reaches is kept on its prediction this long, seconds",
                &T::max_unseen_s),
          Field("track_max_hidden_s", "a track not detected as a bus is dropped this long after its last detection, s",
                &T::max_hidden_s),
          Field("track_min_through", "rays seen through a predicted bus that drop it (at least) ...", &T::min_through),
          Field("track_through_fraction", "... and this fraction of the rays that reach it", &T::through_fraction),
          Field("track_accel_sigma_mps2", "white-noise acceleration of the constant-velocity model, m/s^2",
                &T::accel_sigma_mps2),
          Field("track_position_sigma_m", "a detected centre's noise across the bus, metres", &T::position_sigma_m),
          Field("track_initial_speed_sigma_mps", "a new track's velocity uncertainty, m/s", &T::initial_speed_sigma_mps),
          Field("track_max_speed_mps", "a track faster than this is reset to the detection, m/s", &T::max_speed_mps),
          Field("track_face_keep_s",
                "a confirmed track whose face is seen well is kept this long after its last detection, seconds",
                &T::face_keep_s),
          Field("track_face_confirm_hits", "... confirmed: detected as a bus in this many scans", &T::face_confirm_hits),
          Field("track_face_min_points", "... its face seen well: at least this many returns at it (and fewer through "
                "than track_through_fraction)", &T::face_min_points),
          Field("track_ego_hidden_keep_s",
                "a track that the vehicle's own body hides (the ego box's shadow, no ray reaching it) is kept this "
                "long after it was last seen or detected, seconds (0: as any unseen track)",
                &T::ego_hidden_keep_s),
          Field("track_along_heading",
                "a track's velocity is kept along its bus's long axis after each update (buses do not move sideways)",
                &T::along_heading),
          Field("track_lateral_speed_sigma_mps", "... with this velocity uncertainty across it, m/s",
                &T::lateral_speed_sigma_mps),
          Field("track_rest_speed_mps",
                "a track not detected in a scan whose speed is below this is held at rest until detected again, m/s "
                "(0: off)",
                &T::rest_speed_mps),
          Field("track_max_overlap",
                "of two tracks whose footprints overlap by at least this fraction of the smaller one's, the one "
                "detected longer ago is dropped (0: off)",
                &T::max_overlap),
          Field("track_detection_place_s",
                "a track detected within this many seconds of the epoch is placed where that detection saw it (moved "
                "on by its velocity), not at its filtered centre, which lags when the rig's dead-reckoned position "
                "drifts (0: the filtered centre)",
                &T::detection_place_s),
          Field("track_possible_updates",
                "a possible bus within track_gate_m of a confirmed track that no bus updates moves that track and "
                "counts as its face seen well (not as a detection; it starts no track)",
                &T::possible_updates),
          Field("track_possible_keep_s",
                "... and a confirmed track that a possible bus updated within track_max_unseen_s is kept up to this "
                "long after its last detection, seconds",
                &T::possible_keep_s),
      });
  return group;
}

const FlagGroup<LosOptions>& LosFlags() {
  using L = LosOptions;
  using P = PaperNlosOptions;
  static const FlagGroup<L> group(
      "perception", "perception: NLOS decision, Algorithm 2 and the ray test (perception/skyplot.h LosOptions)",
      {
          Field("area_threshold_deg2", "paper NLOS method: S_threshold of Algorithm 2, square degrees (Table I)",
                &L::paper, &P::area_threshold_deg2),
          Field("theta_threshold_deg", "paper NLOS method: theta_thres, degrees from an edge beam (Table I)", &L::paper,
                &P::theta_threshold_deg),
          Field("nlos_margin_deg", "geometric NLOS method: angular margin of the near-boundary state, degrees",
                &L::margin_deg),
          Field("nlos_geometric_snr",
                "geometric NLOS method: a satellite whose ray enters a bus box but whose C/N0 is at least "
                "--snr_threshold_dbhz is kept as LOS (Algorithm 2's SNR rule)",
                &L::geometric_snr),
          Field("nlos_near_boundary_by_signal",
                "a satellite near the boundary of a bus (either method) is NLOS when its C/N0 is weak by the "
                "possible buses' rule (--nlos_possible_drop_db, ...) and, with --nlos_possible_pseudorange_check, "
                "its pseudorange late",
                &L::near_boundary_by_signal),
          Field("nlos_possible_drop_db",
                "possible bus: a satellite behind it only is NLOS when its C/N0 is this far below the expected "
                "direct C/N0 of its elevation, dB",
                &L::possible, &perception::PossibleBusOptions::drop_db),
          Field("nlos_possible_drop_sigmas",
                "possible bus: ... and at least this many sigmas of the elevation band's C/N0 spread, "
                "(q0.9 - q0.75) / 0.607 (0: --nlos_possible_drop_db only)",
                &L::possible, &perception::PossibleBusOptions::drop_sigmas),
          Field("nlos_possible_quantile",
                "possible bus: the expected direct C/N0 is this quantile of the C/N0 seen so far in the elevation band",
                &L::possible, &perception::PossibleBusOptions::quantile),
          Field("nlos_possible_min_samples", "possible bus: C/N0 values an elevation band needs before it is used",
                &L::possible, &perception::PossibleBusOptions::min_samples),
          Field("nlos_possible_spread_deg",
                "possible bus: an elevation band short of samples is widened by its neighbours up to this far, "
                "degrees",
                &L::possible, &perception::PossibleBusOptions::spread_deg),
          Field("nlos_possible_pseudorange_check",
                "possible bus: a satellite its C/N0 marks stays NLOS only when its pseudorange is late against the "
                "fix of the other satellites by --nlos_possible_min_excess_m (where that fix can be had)",
                &L::possible, &perception::PossibleBusOptions::pseudorange_check),
          Field("nlos_possible_min_excess_m",
                "possible bus: the residual against the fix of the others that a reflected signal shows at least, "
                "metres",
                &L::possible, &perception::PossibleBusOptions::min_excess_m),
          Field("nlos_possible_strong_min_excess_m",
                "possible bus: a satellite the box blocks whose C/N0 is not weak is NLOS too when its pseudorange "
                "is this late against the fix without every satellite the possible buses block (0: off), metres",
                &L::possible, &perception::PossibleBusOptions::strong_min_excess_m),
      },
      {{"margin_deg", "nlos_margin_deg"}, {"geometric_snr", "nlos_geometric_snr"}});
  return group;
}

Result<CropOptions> CropOptionsFromFlags() { return OptionsFromFlags(CropFlags()); }
Result<GroundOptions> GroundOptionsFromFlags() { return OptionsFromFlags(GroundFlags()); }
Result<ClusterOptions> ClusterOptionsFromFlags() { return OptionsFromFlags(ClusterFlags()); }
Result<BoxFitOptions> BoxFitOptionsFromFlags() { return OptionsFromFlags(BoxFitFlags()); }
Result<BusClassOptions> BusClassOptionsFromFlags() { return OptionsFromFlags(BusClassFlags()); }
Result<BusSize> BusSizeFromFlags() { return OptionsFromFlags(BusSizeFlags()); }
Result<LosOptions> LosOptionsFromFlags() { return OptionsFromFlags(LosFlags()); }
Result<TrackerOptions> TrackerOptionsFromFlags() { return OptionsFromFlags(TrackerFlags()); }

Result<DetectorOptions> DetectorOptionsFromFlags() {
  DetectorOptions d;
  Status st = DetectorFlags().Apply(&d);
  if (!st.ok()) return st;
  auto crop = CropOptionsFromFlags();
  auto ground = GroundOptionsFromFlags();
  auto cluster = ClusterOptionsFromFlags();
  auto box = BoxFitOptionsFromFlags();
  auto bus = BusClassOptionsFromFlags();
  auto size = BusSizeFromFlags();
  auto visibility = OptionsFromFlags(VisibilityFlags());
  auto merge = OptionsFromFlags(FaceMergeFlags());
  for (const Status* s : {&crop.status(), &ground.status(), &cluster.status(), &box.status(), &bus.status(),
                          &size.status(), &visibility.status(), &merge.status()}) {
    if (!s->ok()) return *s;
  }
  d.crop = crop.value();
  d.ground = ground.value();
  d.cluster = cluster.value();
  d.box = box.value();
  d.bus = bus.value();
  d.bus_size = size.value();
  d.visibility = visibility.value();
  d.merge = merge.value();
  return Validated(d);
}

std::vector<const FlagGroupBase*> DetectorFlagGroups() {
  return {&CropFlags(),         &GroundFlags(),    &ClusterFlags(),  &BoxFitFlags(), &VisibilityFlags(),
          &FaceMergeFlags(),    &BusClassFlags(),  &BusSizeFlags(),  &DetectorFlags()};
}

}  // namespace skygraph::flags
