#include "apps/flags/lidar_nlos_flags.h"

#include "apps/flags/perception_flags.h"
#include "apps/flags/program.h"
#include "core/file_util.h"

namespace skygraph::flags {
namespace {

// An optional vector override of rig.flags: "" keeps the rig's value.
Status SetOptionalVector(const std::string& name, const std::string& text, std::optional<Eigen::Vector3d>* out) {
  if (text.empty()) {
    out->reset();
    return Status::Ok();
  }
  auto v = ParseNumberList(name, text, 3);
  if (!v.ok()) return v.status();
  *out = Eigen::Vector3d(v.value()[0], v.value()[1], v.value()[2]);
  return Status::Ok();
}

}  // namespace

const FlagGroup<LidarMarkOptions>& LidarMarkFlags() {
  using L = LidarMarkOptions;
  static const FlagGroup<L> group(
      "perception", "LiDAR NLOS marks (apps/lidar_nlos.h LidarNlosOptions)",
      {
          Choice("nlos_method",
                 "NLOS marks from the log's LiDAR: geometric (ray vs extended bus box), paper (Algorithm 2), none; "
                 "auto = geometric when the log has lidar/, else none",
                 std::vector<std::pair<std::string, std::string>>{
                     {"auto", "auto"}, {"geometric", "geometric"}, {"paper", "paper"}, {"none", "none"}},
                 &L::nlos_method),
          Field("lidar_match_tolerance_s", "a scan serves the GNSS epoch within this time, seconds", &L::marker,
                &LidarNlosOptions::match_tolerance_s),
          Custom<L, std::string>(
              "antenna_in_lidar_m", "override rig.flags: antenna phase centre in the LiDAR frame x,y,z, metres",
              [](const L& o) {
                const auto& a = o.marker.antenna_in_lidar_m;
                return a ? FormatNumber(a->x()) + "," + FormatNumber(a->y()) + "," + FormatNumber(a->z()) : "";
              },
              [](const std::string& text, L* o) {
                return SetOptionalVector("antenna_in_lidar_m", text, &o->marker.antenna_in_lidar_m);
              }),
          Custom<L, std::string>(
              "static_heading_deg", "override rig.flags: heading when pose.csv is absent, degrees clockwise from north",
              [](const L& o) {
                const auto& h = o.marker.static_heading_deg;
                return h ? FormatNumber(*h) : std::string();
              },
              [](const std::string& text, L* o) {
                if (text.empty()) {
                  o->marker.static_heading_deg.reset();
                  return Status::Ok();
                }
                auto h = ParseNumberList("static_heading_deg", text, 1);
                if (!h.ok()) return h.status();
                o->marker.static_heading_deg = h.value()[0];
                return Status::Ok();
              }),
      },
      {{"method", "nlos_method"}, {"match_tolerance_s", "lidar_match_tolerance_s"}});
  return group;
}

Result<LidarMarkOptions> LidarMarkOptionsFromFlags(double snr_threshold_dbhz) {
  LidarMarkOptions o;
  const Status st = LidarMarkFlags().Apply(&o);
  if (!st.ok()) return st;
  auto detector = DetectorOptionsFromFlags();
  if (!detector.ok()) return detector.status();
  auto los = LosOptionsFromFlags();
  if (!los.ok()) return los.status();
  o.marker.detector = detector.value();
  o.marker.los = los.value();
  o.marker.los.paper.snr_threshold_dbhz = snr_threshold_dbhz;
  if (o.nlos_method == "paper" || o.nlos_method == "geometric") o.marker.method = o.nlos_method;
  const std::string invalid = o.marker.Validate();
  if (!invalid.empty()) return Result<LidarMarkOptions>::Error(invalid);
  return o;
}

std::vector<const FlagGroupBase*> LidarMarkFlagGroups() {
  return Concat({&LidarMarkFlags(), &LosFlags()}, DetectorFlagGroups());
}

}  // namespace skygraph::flags
