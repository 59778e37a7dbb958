// <mode>.csv: one row per epoch, usable or not (columns in
// docs/skygraph_solve.md); graph modes append their dynamics columns.
#include <string>

#include "apps/solution_output.h"
#include "core/constants.h"
#include "core/file_util.h"
#include "core/geodesy.h"
#include "core/text_format.h"

namespace skygraph {
namespace {

class EpochCsvOutput : public SolutionOutput {
 public:
  explicit EpochCsvOutput(std::unique_ptr<OutputFile> file) : file_(std::move(file)) {}
  void Write(const ModeEpoch& epoch, const std::optional<TruthError>& error) override;
  Status Close() override { return file_->Close(); }

 private:
  std::unique_ptr<OutputFile> file_;
  std::string line_;  // reused formatting buffer
};

void EpochCsvOutput::Write(const ModeEpoch& epoch, const std::optional<TruthError>& error) {
  const EpochSolution& s = epoch.solution;
  const bool pos_ok = s.pos_ecef_m.norm() > 1.0;
  const Llh llh = pos_ok ? EcefToLlh(s.pos_ecef_m) : Llh{};
  std::string& l = line_;
  l.clear();
  const auto fixed = [&l](double v, int precision) {
    AppendFixed(&l, v, precision);
    l += ',';
  };
  const auto integer = [&l](long v) {
    AppendInt(&l, v);
    l += ',';
  };
  integer(s.time.week());
  fixed(s.time.tow_s(), 3);
  fixed(s.solution_time.tow_s(), 3);
  integer(s.usable ? 1 : 0);
  l += s.status;
  l += ',';
  for (int i = 0; i < 3; ++i) fixed(s.pos_ecef_m[i], 4);
  fixed(pos_ok ? llh.lat_rad * kRadToDeg : 0.0, 9);
  fixed(pos_ok ? llh.lon_rad * kRadToDeg : 0.0, 9);
  fixed(pos_ok ? llh.height_m : 0.0, 4);
  for (int i = 0; i < 4; ++i) fixed(s.clock_m[i], 4);
  integer(s.num_tracked);
  integer(s.num_used);
  integer(s.iterations);
  for (const double dop : {s.hdop, s.vdop, s.pdop, s.gdop}) fixed(dop, 3);
  fixed(s.residual_rms_m, 4);
  if (error) {
    fixed(error->e3d_m, 4);
    fixed(error->horizontal_m, 4);
    fixed(error->up_m, 4);
  } else {
    l += ",,,";
  }
  bool first = true;
  for (const SatReport& r : s.sats) {
    if (!r.used) continue;
    if (!first) l += ' ';
    l += r.sat.ToString();
    first = false;
  }
  l += ',';
  first = true;
  for (const SatReport& r : s.sats) {
    if (r.used) continue;
    if (!first) l += ' ';
    l += r.sat.ToString();
    l += ':';
    l += r.rejection == Rejection::kNone ? "not_solved" : RejectionName(r.rejection);
    first = false;
  }
  if (epoch.dynamics) {
    const EpochDynamics& g = *epoch.dynamics;
    const Eigen::Vector3d v_enu =
        pos_ok ? Eigen::Vector3d(RotationEnuFromEcef(llh) * g.vel_ecef_mps) : Eigen::Vector3d::Zero();
    l += ',';
    for (int i = 0; i < 3; ++i) fixed(g.vel_ecef_mps[i], 4);
    for (int i = 0; i < 3; ++i) fixed(v_enu[i], 4);
    fixed(g.clock_drift_mps, 4);
    integer(g.num_doppler_used);
    AppendInt(&l, g.clock_jump ? 1 : 0);
  }
  l += '\n';
  std::fputs(l.c_str(), file_->get());
}

}  // namespace

Result<std::unique_ptr<SolutionOutput>> OpenEpochCsvOutput(const OutputTarget& target) {
  auto file = OutputFile::Open(target.dir + "/" + target.mode + ".csv");
  if (!file.ok()) return file.status();
  std::FILE* f = file.value()->get();
  std::fputs("gps_week,gps_tow_s,solution_tow_s,usable,status,x_m,y_m,z_m,lat_deg,lon_deg,height_m,"
             "clock_gps_m,clock_glo_m,clock_gal_m,clock_bds_m,num_tracked,num_used,iterations,"
             "hdop,vdop,pdop,gdop,residual_rms_m,error_3d_m,error_h_m,error_v_m,used,rejected",
             f);
  if (target.has_dynamics) {
    std::fputs(",vel_x_mps,vel_y_mps,vel_z_mps,vel_e_mps,vel_n_mps,vel_u_mps,clock_drift_mps,num_doppler_used,"
               "clock_jump",
               f);
  }
  std::fputc('\n', f);
  return std::unique_ptr<SolutionOutput>(std::make_unique<EpochCsvOutput>(std::move(file.value())));
}

}  // namespace skygraph
