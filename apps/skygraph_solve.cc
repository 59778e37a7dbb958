// skygraph_solve: per-epoch positions from a log (docs/log_format.md) or a
// RINEX observation + navigation pair, with the paper's snapshot solvers.
// docs/skygraph_solve.md lists the flags and the outputs.
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "apps/log_reader.h"
#include "apps/solve_pipeline.h"
#include "core/geodesy.h"
#include "core/file_util.h"

DEFINE_string(log, "", "log directory (docs/log_format.md); alternative to --obs/--nav");
DEFINE_string(obs, "", "RINEX observation file (plain or .gz)");
DEFINE_string(nav, "", "RINEX navigation file(s), comma separated, merged");
DEFINE_string(modes, "ls,ls_esf,wls_esf,wls_esf_ne",
              "comma-separated modes: ls, ls_esf, wls_esf, wls_esf_ne (snapshot); fgo, fgo_ne, window, window_ne "
              "(factor graph, docs/factor_graph.md)");
DEFINE_string(systems, "G,R,E,C,J", "satellite systems to use: G R E C J");
DEFINE_double(elevation_mask_deg, 20.0, "elevation filter of the *_esf modes, degrees (Table I ele_thres)");
DEFINE_double(cn0_mask_dbhz, 20.0, "C/N0 filter of the *_esf modes, dB-Hz (docs/snapshot_solvers.md)");
DEFINE_string(weighting, "paper", "variance model of the wls_* modes: paper (eq. 8), rtklib, equal");
DEFINE_double(snr_threshold_dbhz, 45.0, "eq. (8) T: C/N0 at and above which the factor is 1 (Table I)");
DEFINE_double(weight_a, 30.0, "eq. (8) a (Table I)");
DEFINE_double(weight_A, 32.0, "eq. (8) A (Table I)");
DEFINE_double(weight_F_dbhz, 10.0, "eq. (8) F, dB-Hz (Table I)");
DEFINE_bool(paper_broadcast_errors, false,
            "paper weighting: add the broadcast models' error variance (URA, iono, tropo residuals) to sigma0^2 W");
DEFINE_double(sigma0_m, 1.0, "sigma of a factor-1 pseudorange (paper and equal weighting), metres");
DEFINE_string(exclude_sats, "", "satellites marked NLOS at every epoch (wls_esf_ne drops them), e.g. G23,G26,C07");
DEFINE_string(nlos_file, "", "per-epoch NLOS marks: CSV gps_week,gps_tow_s,sat[,state,reason] (nlos.csv layout)");
DEFINE_string(nlos_method, "auto",
              "NLOS marks from the log's LiDAR: geometric (ray vs extended bus box), paper (Algorithm 2), none; "
              "auto = geometric when the log has lidar/, else none");
DEFINE_double(lidar_match_tolerance_s, 0.05, "a scan serves the GNSS epoch within this time, seconds");
DEFINE_string(antenna_in_lidar_m, "", "override rig.flags: antenna phase centre in the LiDAR frame x,y,z, metres");
DEFINE_string(static_heading_deg, "", "override rig.flags: heading when pose.csv is absent, degrees clockwise from north");
DEFINE_double(area_threshold_deg2, 10.0, "paper NLOS method: S_threshold of Algorithm 2, square degrees (Table I)");
DEFINE_double(theta_threshold_deg, 5.0, "paper NLOS method: theta_thres, degrees from an edge beam (Table I)");
DEFINE_double(nlos_margin_deg, 0.5, "geometric NLOS method: angular margin of the near-boundary state, degrees");
DEFINE_string(truth, "", "ground truth CSV gps_week,gps_tow_s,lat_deg,lon_deg,height_m (default LOG/truth.csv)");
DEFINE_string(reference_ecef, "", "static reference point x,y,z in metres (instead of --truth)");
DEFINE_bool(reference_from_header, false,
            "static reference = the observation header's APPROX POSITION XYZ raised by ANTENNA: DELTA H");
DEFINE_string(out, "", "output directory (created); empty writes nothing but the table");
DEFINE_string(pos_format, "xyz", "format of <mode>.pos: xyz (ECEF) or llh");
DEFINE_string(iono, "klobuchar",
              "ionosphere: klobuchar, none, iono_free (dual-frequency code combination; satellites without a "
              "second code are left out) or auto (dual-frequency where a satellite has two codes, smoothed over "
              "--iono_smoothing_s, Klobuchar for the rest)");
DEFINE_double(iono_smoothing_s, 120.0, "--iono=auto: span of the line fitted to each satellite's dual-frequency delay, s");
DEFINE_double(iono_min_span_s, 10.0,
              "--iono=auto: time a satellite's fit must span (and 5 delays) before it calibrates the broadcast model, s");
DEFINE_bool(iono_calibrate, true,
            "--iono=auto: scale the broadcast model to the dual-frequency delays (false: each satellite's own delay)");
DEFINE_string(second_frequency, "default",
              "second code of the dual-frequency ionosphere: default (GPS L2 then L5, GLONASS G2, Galileo E5a then "
              "E5b, BeiDou B3I then B2I) or rtklib243 (L2, G2, E5b, B2I: rnx2rtkp's l1+l2)");
DEFINE_string(beidou_iono, "bds", "Klobuchar coefficients for BeiDou: bds (its own when the nav file has them) or gps");
DEFINE_string(tropo, "saastamoinen", "troposphere model: saastamoinen or none");
DEFINE_string(group_delay, "icd", "satellite group delays: icd, or rtklib243 (as RTKLIB 2.4.3: Galileo BGD E5a/E1 for every message)");
// Factor-graph modes (docs/factor_graph.md); defaults are GraphOptions'.
DEFINE_int32(window_epochs, 10, "window modes: epochs in the sliding window");
DEFINE_bool(marginalize, true, "window modes: marginalise the oldest epoch into a prior (false: drop it)");
DEFINE_bool(smoothed, false, "window modes: report each epoch when it leaves the window (lag window_epochs-1) "
                             "instead of in real time");
DEFINE_string(nlos_policy, "drop", "*_ne graph modes: drop NLOS satellites, or inflate their sigmas");
DEFINE_double(nlos_inflation, 10.0, "--nlos_policy=inflate: factor on the sigma of NLOS pseudoranges and Dopplers");
DEFINE_string(robust_loss, "cauchy", "graph modes: loss on pseudorange and Doppler residuals: none, huber, cauchy");
DEFINE_double(robust_scale, 0.5, "graph modes: scale of the robust loss, in sigmas");
DEFINE_bool(doppler, true, "graph modes: Doppler factors");
DEFINE_double(doppler_sigma_mps, 0.05, "graph modes: sigma of a factor-1 Doppler range rate (eq. (8) scaled), m/s");
DEFINE_bool(tdcp, true, "graph modes: time-differenced carrier-phase factors between consecutive epochs");
DEFINE_double(tdcp_sigma_m, 0.03, "graph modes: sigma of a factor-1 (eq. (8)) carrier-phase difference, m");
DEFINE_double(tdcp_robust_scale, 1.0, "graph modes: Cauchy scale on TDCP residuals, sigmas");
DEFINE_double(tdcp_slip_cycles, 1.0,
              "graph modes: cycle-slip threshold on the phase change against the Doppler prediction, cycles per "
              "second of epoch interval");
DEFINE_double(tdcp_max_dt_s, 5.0, "graph modes: no TDCP factor across a longer epoch interval, s");
DEFINE_string(motion, "cv",
              "graph modes: motion model between epochs: cv (constant velocity), static, auto (cv, static where a "
              "zero-velocity test finds the receiver standing), none");
DEFINE_double(accel_psd_h, 1.0, "graph modes: horizontal acceleration PSD, m^2/s^3 (static: random walk PSD)");
DEFINE_double(accel_psd_v, 0.1, "graph modes: vertical acceleration PSD, m^2/s^3");
DEFINE_double(motion_robust_scale, 0.0,
              "graph modes: Cauchy scale on the motion factors (manoeuvres the model does not expect), 0: none");
DEFINE_double(static_speed_mps, 0.1, "graph modes, --motion=auto: the receiver stands below this tested speed, m/s");
DEFINE_double(static_psd, 1e-4, "graph modes, --motion=auto: position random walk PSD of static links, m^2/s");
DEFINE_bool(clock_model, true, "graph modes: clock and clock-drift factors between epochs");
DEFINE_double(clock_psd, 1.0, "graph modes: receiver clock (and inter-system bias) random walk PSD, m^2/s");
DEFINE_double(clock_drift_psd, 1.0, "graph modes: clock drift random walk PSD, m^2/s^3");
DEFINE_double(clock_jump_m, 100.0, "graph modes: a clock change this far from the drift prediction is a jump, m");
DEFINE_double(max_coast_s, 30.0, "graph modes: epochs without pseudoranges stay usable this long, s");
DEFINE_int32(max_solver_iterations, 10, "graph modes: Ceres iterations per solve");
DEFINE_bool(sat_csv, false, "also write <mode>_sats.csv (one row per satellite and epoch)");
DEFINE_int32(max_epochs, 0, "stop after this many epochs (0: all)");
DEFINE_bool(quiet, false, "do not print the summary table");

namespace skygraph {
namespace {

Result<SolveConfig> ConfigFromFlags() {
  SolveConfig c;
  std::string truth_path = FLAGS_truth;
  bool has_lidar = false;
  if (!FLAGS_log.empty()) {
    auto paths = LocateLog(FLAGS_log);
    if (!paths.ok()) return paths.status();
    has_lidar = !paths->lidar_index.empty();
    c.obs_path = paths->obs;
    c.nav_paths = paths->nav;
    if (truth_path.empty() && FLAGS_reference_ecef.empty() && !FLAGS_reference_from_header) truth_path = paths->truth;
  }
  if (!FLAGS_obs.empty()) c.obs_path = FLAGS_obs;
  if (!FLAGS_nav.empty()) c.nav_paths = SplitList(FLAGS_nav, ',');
  if (c.obs_path.empty() || c.nav_paths.empty()) {
    return Result<SolveConfig>::Error("give --log=DIR or --obs=FILE --nav=FILE[,FILE...]");
  }
  c.modes = SplitList(FLAGS_modes, ',');

  c.measurement.systems.fill(false);
  for (const std::string& s : SplitList(FLAGS_systems, ',')) {
    const auto sys = s.size() == 1 ? SystemFromLetter(s[0]) : std::nullopt;
    if (!sys || s[0] == ' ') return Result<SolveConfig>::Error("--systems: unknown system '" + s + "' (G R E C J)");
    c.measurement.systems[static_cast<int>(*sys)] = true;
  }
  if (!ParseIonoModel(FLAGS_iono, &c.measurement.iono)) {
    return Result<SolveConfig>::Error("--iono: expected klobuchar, none, iono_free or auto");
  }
  c.measurement.dual_iono.window_s = FLAGS_iono_smoothing_s;
  c.measurement.dual_iono.min_span_s = FLAGS_iono_min_span_s;
  c.measurement.dual_iono.calibrate = FLAGS_iono_calibrate;
  if (FLAGS_second_frequency == "rtklib243") c.obs_codes.second = ObsCodePriority::Rtklib243SecondCodes();
  else if (FLAGS_second_frequency != "default") return Result<SolveConfig>::Error("--second_frequency: expected default or rtklib243");
  if (FLAGS_beidou_iono != "bds" && FLAGS_beidou_iono != "gps") {
    return Result<SolveConfig>::Error("--beidou_iono: expected bds or gps");
  }
  c.measurement.beidou_klobuchar = FLAGS_beidou_iono == "bds";
  if (FLAGS_tropo != "saastamoinen" && FLAGS_tropo != "none") {
    return Result<SolveConfig>::Error("--tropo: expected saastamoinen or none");
  }
  c.measurement.troposphere = FLAGS_tropo == "saastamoinen";
  if (FLAGS_group_delay == "icd") c.measurement.group_delay = GroupDelayModel::kIcd;
  else if (FLAGS_group_delay == "rtklib243") c.measurement.group_delay = GroupDelayModel::kRtklib243;
  else return Result<SolveConfig>::Error("--group_delay: expected icd or rtklib243");

  SnapshotOptions& s = c.snapshot;
  s.elevation_mask_deg = FLAGS_elevation_mask_deg;
  s.cn0_mask_dbhz = FLAGS_cn0_mask_dbhz;
  if (!ParseWeightingModel(FLAGS_weighting, &s.weighting)) {
    return Result<SolveConfig>::Error("--weighting: expected paper, rtklib or equal");
  }
  s.paper.threshold_dbhz = FLAGS_snr_threshold_dbhz;
  s.paper.a = FLAGS_weight_a;
  s.paper.broadcast_errors = FLAGS_paper_broadcast_errors;
  s.paper.A = FLAGS_weight_A;
  s.paper.floor_dbhz = FLAGS_weight_F_dbhz;
  s.paper.sigma0_m = FLAGS_sigma0_m;
  s.equal_sigma_m = FLAGS_sigma0_m;

  GraphOptions& g = c.graph;
  g.window_epochs = FLAGS_window_epochs;
  g.marginalize = FLAGS_marginalize;
  g.smoothed_output = FLAGS_smoothed;
  if (!ParseNlosPolicy(FLAGS_nlos_policy, &g.nlos_policy)) {
    return Result<SolveConfig>::Error("--nlos_policy: expected drop or inflate");
  }
  g.nlos_inflation = FLAGS_nlos_inflation;
  if (!ParseRobustLoss(FLAGS_robust_loss, &g.robust_loss)) {
    return Result<SolveConfig>::Error("--robust_loss: expected none, huber or cauchy");
  }
  g.robust_scale = FLAGS_robust_scale;
  g.use_doppler = FLAGS_doppler;
  g.doppler_sigma_mps = FLAGS_doppler_sigma_mps;
  g.use_tdcp = FLAGS_tdcp;
  g.tdcp_sigma_m = FLAGS_tdcp_sigma_m;
  g.tdcp_robust_scale = FLAGS_tdcp_robust_scale;
  g.tdcp_slip_cycles = FLAGS_tdcp_slip_cycles;
  g.tdcp_max_dt_s = FLAGS_tdcp_max_dt_s;
  g.use_motion = FLAGS_motion != "none";
  if (g.use_motion && !ParseMotionModel(FLAGS_motion, &g.motion)) {
    return Result<SolveConfig>::Error("--motion: expected cv, static, auto or none");
  }
  g.accel_psd_h_m2ps3 = FLAGS_accel_psd_h;
  g.accel_psd_v_m2ps3 = FLAGS_accel_psd_v;
  g.motion_robust_scale = FLAGS_motion_robust_scale;
  g.static_speed_mps = FLAGS_static_speed_mps;
  g.static_psd_h_m2ps = FLAGS_static_psd;
  g.static_psd_v_m2ps = FLAGS_static_psd;
  g.use_clock = FLAGS_clock_model;
  g.clock_psd_m2ps = FLAGS_clock_psd;
  g.clock_drift_psd_m2ps3 = FLAGS_clock_drift_psd;
  g.clock_jump_m = FLAGS_clock_jump_m;
  g.max_coast_s = FLAGS_max_coast_s;
  g.max_solver_iterations = FLAGS_max_solver_iterations;

  auto excl = ParseSatList(FLAGS_exclude_sats);
  if (!excl.ok()) return Result<SolveConfig>::Error("--exclude_sats: " + excl.message());
  c.exclude_sats = excl.value();
  c.nlos_file = FLAGS_nlos_file;

  // LiDAR NLOS marks (docs/perception.md). SNR_threshold of Algorithm 2 is
  // Table I's 45 dB-Hz, the same T as eq. (8): one flag for both.
  c.log_dir = FLAGS_log;
  if (FLAGS_nlos_method == "auto") {
    c.nlos_method = has_lidar ? "geometric" : "";
  } else if (FLAGS_nlos_method == "none") {
    c.nlos_method = "";
  } else if (FLAGS_nlos_method == "paper" || FLAGS_nlos_method == "geometric") {
    c.nlos_method = FLAGS_nlos_method;
  } else {
    return Result<SolveConfig>::Error("--nlos_method: expected auto, geometric, paper or none");
  }
  c.lidar.match_tolerance_s = FLAGS_lidar_match_tolerance_s;
  c.lidar.los.paper.area_threshold_deg2 = FLAGS_area_threshold_deg2;
  c.lidar.los.paper.snr_threshold_dbhz = FLAGS_snr_threshold_dbhz;
  c.lidar.los.paper.theta_threshold_deg = FLAGS_theta_threshold_deg;
  c.lidar.los.margin_deg = FLAGS_nlos_margin_deg;
  if (!FLAGS_antenna_in_lidar_m.empty()) {
    auto a = ParseNumberList("antenna_in_lidar_m", FLAGS_antenna_in_lidar_m, 3);
    if (!a.ok()) return a.status();
    c.lidar.antenna_in_lidar_m = Eigen::Vector3d(a.value()[0], a.value()[1], a.value()[2]);
  }
  if (!FLAGS_static_heading_deg.empty()) {
    auto h = ParseNumberList("static_heading_deg", FLAGS_static_heading_deg, 1);
    if (!h.ok()) return h.status();
    c.lidar.static_heading_deg = h.value()[0];
  }

  if (!FLAGS_reference_ecef.empty()) {
    auto xyz = ParseNumberList("reference_ecef", FLAGS_reference_ecef, 3);
    if (!xyz.ok()) return xyz.status();
    const Eigen::Vector3d p(xyz.value()[0], xyz.value()[1], xyz.value()[2]);
    if (p.norm() < 6.0e6) return Result<SolveConfig>::Error("--reference_ecef: expected ECEF x,y,z in metres (|p| >= 6000 km)");
    c.truth = std::make_shared<Truth>(Truth::Static(p));
  } else if (FLAGS_reference_from_header) {
    auto obs = RinexObsReader::Open(c.obs_path);
    if (!obs.ok()) return obs.status();
    const RinexObsHeader& h = obs.value()->header();
    if (h.approx_position_ecef_m.norm() < 6.0e6) {
      return Result<SolveConfig>::Error(c.obs_path + ": header has no APPROX POSITION XYZ for --reference_from_header");
    }
    const Eigen::Vector3d up = EnuToEcef(Eigen::Vector3d(0, 0, h.antenna_delta_hen_m.x()), h.approx_position_ecef_m);
    c.truth = std::make_shared<Truth>(Truth::Static(up));
  } else if (!truth_path.empty()) {
    auto truth = Truth::ReadCsv(truth_path);
    if (!truth.ok()) return truth.status();
    c.truth = std::make_shared<Truth>(std::move(truth.value()));
  }

  if (FLAGS_pos_format == "xyz") c.pos_format = PosFormat::kXyz;
  else if (FLAGS_pos_format == "llh") c.pos_format = PosFormat::kLlh;
  else return Result<SolveConfig>::Error("--pos_format: expected xyz or llh");
  c.out_dir = FLAGS_out;
  c.write_sat_csv = FLAGS_sat_csv;
  c.max_epochs = FLAGS_max_epochs;
  std::vector<gflags::CommandLineFlagInfo> flags;
  gflags::GetAllFlags(&flags);
  for (const auto& f : flags) {
    if (f.filename.find("skygraph_solve") != std::string::npos) c.settings.push_back("--" + f.name + "=" + f.current_value);
  }
  const std::string invalid = c.Validate();
  if (!invalid.empty()) return Result<SolveConfig>::Error(invalid);
  return c;
}

int Main() {
  auto config = ConfigFromFlags();
  if (!config.ok()) {
    std::cerr << "skygraph_solve: " << config.message() << "\n";
    return 2;
  }
  if (!config->out_dir.empty()) {
    if (!MakeDirs(config->out_dir)) {
      std::cerr << "skygraph_solve: " << config->out_dir << ": cannot create the output directory\n";
      return 2;
    }
    std::FILE* f = std::fopen((config->out_dir + "/skygraph_solve.flags").c_str(), "w");
    if (f != nullptr) {
      for (const std::string& s : config->settings) std::fprintf(f, "%s\n", s.c_str());
      std::fclose(f);
    }
  }
  auto summary = RunSolve(config.value());
  if (!summary.ok()) {
    std::cerr << "skygraph_solve: " << summary.message() << "\n";
    return 1;
  }
  for (const std::string& m : summary->obs_stats.messages) std::cerr << "warning: " << m << "\n";
  for (const std::string& m : summary->nav_stats.messages) std::cerr << "warning: " << m << "\n";
  if (!config->out_dir.empty()) {
    const Status st = WriteSummaryJson(config->out_dir + "/summary.json", summary.value());
    if (!st.ok()) {
      std::cerr << "skygraph_solve: " << st.message() << "\n";
      return 1;
    }
  }
  if (!FLAGS_quiet) std::cout << FormatSummaryTable(summary.value());
  return 0;
}

}  // namespace
}  // namespace skygraph

int main(int argc, char** argv) {
  gflags::SetUsageMessage("skygraph_solve --log=DIR | --obs=FILE --nav=FILE[,FILE] [--modes=...] [--out=DIR]");
  gflags::ParseCommandLineFlags(&argc, &argv, true);
  google::InitGoogleLogging(argv[0]);
  return skygraph::Main();
}
