// Factor-graph solvers over a sequence of measurement sets
// (docs/factor_graph.md):
//   WindowSolver  sliding window of N epochs; the oldest epoch is
//                 marginalised into a Gaussian prior (Schur complement) or,
//                 as a baseline, dropped. Real-time output (the estimate of
//                 epoch k uses data up to k) or smoothed (each epoch reported
//                 when it leaves the window).
//   BatchSolver   one graph over the whole log (fgo), initialised by a
//                 real-time window pass; or overlapping segments of it
//                 joined at marginal priors (--fgo_segment_epochs).
// States per epoch: position (ECEF), velocity (ECEF), one clock per clock
// group observed (or carried by the clock model), one common clock drift.
// Factors: pseudorange, Doppler, motion, clock, clock drift, priors.
#pragma once

#include <array>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/measurement.h"
#include "core/snapshot_solver.h"
#include "factors/graph_options.h"

namespace ceres {
class LossFunction;
class Problem;
}  // namespace ceres

namespace skygraph {

// Carrier-phase time differences over a run (summary.json "tdcp").
struct TdcpStats {
  int candidates = 0;      // satellite pairs of consecutive epochs with carrier phase on both
  int used = 0;            // of them, entered as TDCP factors
  int slips_lli = 0;       // rejected: loss of lock (LLI bit 0)
  int slips_half_cycle = 0;  // rejected: the half-cycle flag (LLI bit 1) changed
  int slips_doppler = 0;   // rejected: phase change against the Doppler prediction
  std::map<SatId, int> slips;  // all rejections per satellite
};

// One epoch's estimate: the snapshot solution's fields plus the dynamics.
struct GraphEpochSolution {
  EpochSolution sol;  // position, covariance (window: marginal; fgo: that of the real-time pass), clocks, counts, sats
  Eigen::Vector3d vel_ecef_mps = Eigen::Vector3d::Zero();
  double clock_drift_mps = 0.0;    // c * receiver clock drift
  bool velocity_estimated = false;
  int num_doppler_used = 0;
  bool clock_jump = false;         // a receiver clock jump was detected before this epoch
  bool stationary = false;         // the zero-velocity test found the receiver standing (motion auto)
  double test_speed_mps = 0.0;     // the speed of that test (NaN: not testable)
  int num_tdcp_used = 0;           // carrier-phase differences to the previous epoch
};

namespace graph_internal {

// An epoch in the graph: its measurements, the precomputed factor terms at
// its linearisation point, and its state blocks.
struct Node {
  struct Pseudorange {
    int index;   // into set.meas
    int group;   // clock group
    Eigen::Vector3d sat_m;
    double corrected_m;
    double sigma_m;
  };
  struct Doppler {
    int index;
    Eigen::Vector3d sat_m, sat_vel_mps;
    double range_rate_mps;
    double sigma_mps;
  };
  // A satellite tracked without a slip since the previous node.
  struct Tdcp {
    int prev_index;  // into the previous node's set.meas
    int index;       // into set.meas
  };
  MeasurementSet set;
  EpochSolution snapshot;
  Eigen::Vector3d lin_m = Eigen::Vector3d::Zero();
  std::vector<Pseudorange> pr;
  std::vector<Doppler> dop;
  std::vector<Tdcp> tdcp;
  std::vector<Rejection> rejection;   // per set.meas
  std::vector<double> sigma_m;        // per set.meas: pseudorange sigma used (0 when not used)
  std::array<bool, kNumClockGroups> has_clock{};
  // State blocks (Ceres parameter blocks point here).
  double pos[3] = {0, 0, 0};
  double vel[3] = {0, 0, 0};
  double drift[1] = {0};
  double clock[kNumClockGroups] = {0, 0, 0, 0, 0, 0};
  // Links.
  bool linked = false;       // motion/clock factors to the previous node
  double dt_s = 0.0;         // time since the previous node
  bool clock_jump = false;   // no clock factors to the previous node
  bool start = false;        // first node of a graph segment: start priors
  bool stationary = false;   // zero-velocity test (motion auto)
  double test_speed_mps = std::numeric_limits<double>::quiet_NaN();
  bool static_link = false;  // motion auto: static model to the previous node (both stationary)
  double start_drift = 0.0;  // mean of the drift prior
  double since_pr_s = 0.0;   // time since the last node with pseudoranges (0 when this one has some)
  // Makes this node the first of a graph segment: the start priors, the
  // drift's at its present estimate (a prior dropped or not formed).
  void RestartChain() {
    start = true;
    start_drift = drift[0];
  }
  // Results.
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  int iterations = 0;
  bool solver_ok = false;
};

// A marginalisation prior: the data of a MarginalPriorFactor on given blocks.
struct MarginalPrior {
  std::vector<double*> blocks;
  std::vector<int> sizes;
  Eigen::MatrixXd s;
  Eigen::VectorXd r0, x0;
};

// The shared machinery: epoch preparation and factor construction.
class GraphCore {
 public:
  GraphCore(const GraphOptions& options, const NavData& nav, const MeasurementOptions& mopt);
  ~GraphCore();
  const GraphOptions& options() const { return options_; }
  bool HasVelocity() const { return options_.use_doppler || options_.use_motion; }
  bool HasDrift() const { return options_.use_doppler || options_.use_clock; }
  // Initialises a node from its snapshot and the previous node (nullptr: none):
  // link, linearisation point, geometry, factor terms, initial state, the
  // carrier phases tracked without a slip since prev (counted in stats).
  // Returns false when the node cannot enter the graph (no initial fix).
  bool Initialize(Node* node, const Node* prev, TdcpStats* stats) const;
  // Recomputes geometry and factor terms at the node's current position.
  void Prepare(Node* node, const Node* prev) const;
  void AddNodeFactors(ceres::Problem* problem, Node* node) const;
  void AddLinkFactors(ceres::Problem* problem, Node* prev, Node* node) const;
  void AddStartPriors(ceres::Problem* problem, Node* node) const;
  static void AddMarginalPrior(ceres::Problem* problem, const MarginalPrior& prior);
  // Parameter blocks of a node, in a fixed order, with their sizes.
  void Blocks(Node* node, std::vector<double*>* blocks, std::vector<int>* sizes) const;
  GraphEpochSolution Report(const Node& node) const;
  // A solution for an epoch that did not enter the graph.
  static GraphEpochSolution Unsolved(const MeasurementSet& set, const EpochSolution& snapshot, const std::string& why);

 private:
  GraphOptions options_;
  const NavData* nav_;
  MeasurementOptions mopt_;
  SnapshotSolver weighting_;  // eq. (8) variance and the wls_esf selection masks
  // The cycle-slip tests of the pairs (prev, node): LLI, half cycle, Doppler.
  void SelectTdcp(Node* node, const Node* prev, TdcpStats* stats) const;
  // The zero-velocity test: the velocity from the TDCP displacement to prev
  // (static_min_tdcp pairs at least), else from the Dopplers.
  void TestStationary(Node* node, const Node* prev) const;
  // The TDCP factor's phase difference d and sigma of a pair (tdcp_factor.h).
  bool TdcpTerms(const Node& prev, const Node& node, const Node::Tdcp& t, double* d_m, double* sigma_m) const;
  std::unique_ptr<ceres::LossFunction> loss_;
  std::unique_ptr<ceres::LossFunction> tdcp_loss_;
  std::unique_ptr<ceres::LossFunction> motion_loss_;
};

}  // namespace graph_internal

class WindowSolver {
 public:
  WindowSolver(const GraphOptions& options, const NavData& nav, const MeasurementOptions& measurement_options);
  ~WindowSolver();
  // Adds one epoch (its measurement set, with line-of-sight marks, and the
  // epoch's snapshot solution for initialisation) and returns the estimates
  // that became final: real time, epoch k itself; smoothed, the epoch
  // leaving the window (none while the window fills).
  std::vector<GraphEpochSolution> AddEpoch(const MeasurementSet& set, const EpochSolution& snapshot);
  // Smoothed output: the epochs still in the window. Real time: nothing.
  std::vector<GraphEpochSolution> Flush();
  const GraphOptions& options() const { return core_.options(); }
  // Keep every node after it leaves the window (the batch solver's initialisation).
  void set_archive(bool archive) { archive_ = archive; }
  std::vector<std::unique_ptr<graph_internal::Node>>* archive() { return &archived_; }
  // Moves the nodes still in the window into the archive.
  void ArchiveWindow();
  // Nodes that entered the graph so far (archived + in the window).
  int NumNodes() const { return nodes_added_; }
  // Nodes in the window now.
  int size() const { return static_cast<int>(window_.size()); }
  const TdcpStats& tdcp_stats() const { return tdcp_stats_; }
  // Times the marginal prior was dropped as inconsistent (GraphOptions::prior_reset_epochs).
  int prior_resets() const { return prior_resets_; }

 private:
  void Solve();
  // The fraction of a node's used pseudoranges beyond prior_reset_sigmas at
  // its estimate (at == nullptr) or at a snapshot fix and its clocks (0 without any).
  double OutlierFraction(const graph_internal::Node& node, const EpochSolution* at) const;
  void RemoveOldest(std::vector<GraphEpochSolution>* out);
  void Restart(std::vector<GraphEpochSolution>* out);

  graph_internal::GraphCore core_;
  std::deque<std::unique_ptr<graph_internal::Node>> window_;
  std::unique_ptr<graph_internal::MarginalPrior> prior_;  // on window_.front()
  bool archive_ = false;
  int nodes_added_ = 0;
  TdcpStats tdcp_stats_;
  int inconsistent_epochs_ = 0;  // consecutive epochs over prior_reset_fraction
  int prior_resets_ = 0;
  std::vector<std::unique_ptr<graph_internal::Node>> archived_;
};

// fgo: a graph over the log, initialised by a real-time window pass (a
// WindowSolver that keeps its nodes). fgo_segment_epochs = 0: one problem
// over the whole log, solved by Finish. N = fgo_segment_epochs > 0 with
// overlap M (docs/factor_graph.md, "Segmented fgo"): when N + M nodes (at
// least N + 1) have left the window pass, the segment of the first N + M is
// solved with, on its first node, the marginal prior of everything before
// it; its first N epochs are returned, marginalised one by one onto the
// node after them (the next segment's first), and dropped.
class BatchSolver {
 public:
  BatchSolver(const GraphOptions& options, const NavData& nav, const MeasurementOptions& measurement_options);
  ~BatchSolver();
  // Adds one epoch (as WindowSolver::AddEpoch) and returns the estimates that
  // became final, in epoch order: none with fgo_segment_epochs = 0; with
  // segments, a solved segment's output epochs and the epochs before them
  // that did not enter the graph (no initial fix).
  std::vector<GraphEpochSolution> AddEpoch(const MeasurementSet& set, const EpochSolution& snapshot);
  // Solves what is held (the whole log, or the last segment) and returns it;
  // `revise`, when given, first may change each held epoch's measurement set
  // (e.g. a calibration known only at the end) and says whether it did; the
  // changed epochs are linearised again before the solve.
  std::vector<GraphEpochSolution> Finish(const std::function<bool(MeasurementSet*)>& revise = nullptr);
  // The whole log at once: AddEpoch for each, then Finish. One solution per
  // input epoch, in order. sets and snapshots have the same size.
  // tdcp_stats (optional) receives the carrier-phase statistics.
  std::vector<GraphEpochSolution> Solve(const std::vector<MeasurementSet>& sets,
                                        const std::vector<EpochSolution>& snapshots,
                                        TdcpStats* tdcp_stats = nullptr) const;
  const GraphOptions& options() const { return options_; }
  const TdcpStats& tdcp_stats() const { return window_.tdcp_stats(); }
  int prior_resets() const { return window_.prior_resets(); }  // of the initialising window pass
  // Measurement sets held now: the nodes waiting for their segment and those
  // of the window pass. With segments at most N + max(M, 1) + window_epochs.
  int HeldSets() const { return static_cast<int>(nodes_.size()) + window_.size(); }
  int SegmentsSolved() const { return segments_; }

 private:
  // An epoch not yet returned: a node of nodes_ (in order), or the solution
  // of an epoch that did not enter the graph.
  struct Pending {
    bool has_node = false;
    GraphEpochSolution unsolved;
  };
  void TakeArchive();                   // the nodes that left the window pass into nodes_
  void SolveSegment(size_t count, bool progress);  // nodes_[0, count), the prior on the first
  // Returns the pending epochs up to the node_count-th node (marginalising
  // each onto the next when `marginalize`), and the unsolved ones after them.
  void Release(size_t node_count, bool marginalize, std::vector<GraphEpochSolution>* out);

  GraphOptions options_;
  const NavData* nav_;
  MeasurementOptions mopt_;
  graph_internal::GraphCore core_;
  WindowSolver window_;  // the real-time initialisation pass
  std::deque<Pending> pending_;
  std::deque<std::unique_ptr<graph_internal::Node>> nodes_;
  std::unique_ptr<graph_internal::MarginalPrior> prior_;  // on nodes_.front() after a segment's output
  graph_internal::Node before_;  // has_clock of the node before nodes_.front() (the clocks Prepare carries)
  bool joined_ = false;          // nodes_.front() follows released epochs: its start is the join's
  int segments_ = 0;
};

}  // namespace skygraph
