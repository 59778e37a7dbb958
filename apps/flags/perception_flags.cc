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

const FlagGroup<CropOptions>& CropFlags() {
  using C = CropOptions;
  static const FlagGroup<C> group(
      "perception", "perception: crop (perception/segmentation.h CropOptions)",
      {
          Custom<C, std::string>(
              "ego_box_m", "the car's own returns: xmin,ymin,zmin,xmax,ymax,zmax in the LiDAR frame, metres",
              [](const C& o) {
                std::string text;
                for (int i = 0; i < 6; ++i) {
                  text += (i ? "," : "") + FormatNumber(i < 3 ? o.ego_min_m[i] : o.ego_max_m[i - 3]);
                }
                return text;
              },
              [](const std::string& text, C* o) {
                auto box = ParseNumberList("ego_box_m", text, 6);
                if (!box.ok()) return box.status();
                for (int i = 0; i < 3; ++i) {
                  o->ego_min_m[i] = static_cast<float>(box.value()[i]);
                  o->ego_max_m[i] = static_cast<float>(box.value()[i + 3]);
                }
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
          Numbers<B, double>("bus_length_range_m", "accepted measured length, min,max metres",
                             {&B::min_length_m, &B::max_length_m}),
          Numbers<B, double>("bus_width_range_m", "accepted measured width, min,max metres",
                             {&B::min_width_m, &B::max_width_m}),
          Numbers<B, double>("bus_height_range_m", "accepted measured height, min,max metres",
                             {&B::min_height_m, &B::max_height_m}),
          Field("bus_max_bottom_m", "a bus's lowest point is at most this above the local ground, metres",
                &B::max_bottom_above_ground_m),
          Field("bus_min_points", "fewer points cannot give a reliable size", &B::min_points),
          Field("bus_tall_min_height_m",
                "end-on or occluded bus: a shorter box is a bus when its measured height reaches this, metres "
                "(0: off)",
                &B::tall_min_height_m),
          Field("bus_tall_min_width_m", "end-on rule: its width at least this (at most the width range's max), metres",
                &B::tall_min_width_m),
          Field("bus_tall_min_length_m", "end-on rule: its length at least this, metres", &B::tall_min_length_m),
          Field("bus_tall_min_band_fill", "end-on rule: its 0.3-1.5 m band spans at least this fraction of its width",
                &B::tall_min_band_fill),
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
      },
      {{"margin_deg", "nlos_margin_deg"}});
  return group;
}

Result<CropOptions> CropOptionsFromFlags() { return OptionsFromFlags(CropFlags()); }
Result<GroundOptions> GroundOptionsFromFlags() { return OptionsFromFlags(GroundFlags()); }
Result<ClusterOptions> ClusterOptionsFromFlags() { return OptionsFromFlags(ClusterFlags()); }
Result<BoxFitOptions> BoxFitOptionsFromFlags() { return OptionsFromFlags(BoxFitFlags()); }
Result<BusClassOptions> BusClassOptionsFromFlags() { return OptionsFromFlags(BusClassFlags()); }
Result<BusSize> BusSizeFromFlags() { return OptionsFromFlags(BusSizeFlags()); }
Result<LosOptions> LosOptionsFromFlags() { return OptionsFromFlags(LosFlags()); }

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
  for (const Status* s : {&crop.status(), &ground.status(), &cluster.status(), &box.status(), &bus.status(),
                          &size.status()}) {
    if (!s->ok()) return *s;
  }
  d.crop = crop.value();
  d.ground = ground.value();
  d.cluster = cluster.value();
  d.box = box.value();
  d.bus = bus.value();
  d.bus_size = size.value();
  return Validated(d);
}

std::vector<const FlagGroupBase*> DetectorFlagGroups() {
  return {&CropFlags(), &GroundFlags(), &ClusterFlags(), &BoxFitFlags(), &BusClassFlags(), &BusSizeFlags(),
          &DetectorFlags()};
}

}  // namespace skygraph::flags
