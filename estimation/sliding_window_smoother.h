// The factor graph behind fused_leg_imu and batch_leg_imu: nodes (T_w_b, v_w_b, biases) at a
// fixed rate joined by IMU preintegration factors (Forster et al. 2017), footholds
// (landmarks alive from touchdown to liftoff) tied to the nodes by leg-kinematics factors,
// and a Gaussian prior that carries what the window has forgotten.
//
// Sliding window: after each solve, nodes beyond `window_nodes` are marginalised oldest
// first by Schur complement into the prior (Sibley et al. 2010; Leutenegger et al., OKVIS,
// 2015; Qin et al., VINS-Mono, 2018), together with the footholds no later node sees.
// The graph stays small and the solve time flat however long the robot walks.
//
// Batch: with keep_history the marginalised nodes, footholds and factors are archived
// (their states frozen at their last window estimate, which is a good starting point), and
// SolveBatch() re-solves everything jointly without the marginal priors — full smoothing,
// the accuracy reference for the window.
//
// The state layout is state_blocks.h's; the problem is rebuilt from the factor lists at each
// solve (cheap at this size) so that blocks and factors can come and go freely.
#ifndef FREEDOG_ESTIMATION_SLIDING_WINDOW_SMOOTHER_H_
#define FREEDOG_ESTIMATION_SLIDING_WINDOW_SMOOTHER_H_

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <ceres/ceres.h>
#include <Eigen/Core>

#include "estimation/imu_preintegration.h"
#include "estimation/leg_kinematics_factor.h"
#include "estimation/marginalization.h"
#include "estimation/prior_factors.h"
#include "estimation/state_blocks.h"
#include "kinematics/rigid_transform.h"

namespace freedog {

struct SlidingWindowOptions {
  // Nodes kept in the window (>= 2). At the default 10 Hz node rate, 1 s: two footfalls of
  // the crawl, enough to see each stance foot from several nodes.
  int window_nodes = 10;
  // Keep marginalised states and factors for SolveBatch (memory grows with the run).
  bool keep_history = false;
  // Gauss-Newton/LM iterations per window solve; the window starts near its optimum (only
  // the newest node is new), so few are needed.
  int max_iterations = 6;
  // Time budget per window solve [s]; Ceres stops there and the summary says so.
  double max_solver_time_s = 0.008;
  // Linear solver for the window (chosen by bench_estimator; see docs/architecture.md).
  ceres::LinearSolverType linear_solver = ceres::DENSE_SCHUR;
  // Iterations for SolveBatch.
  int batch_max_iterations = 30;
  // Robust loss on the leg-kinematics factors, in whitened units (sigma): a slipping foot's
  // residual grows far beyond it and is down-weighted instead of dragging the body along.
  enum class Loss { kNone, kHuber, kCauchy };
  Loss leg_loss = Loss::kHuber;
  double leg_loss_scale = 3.0;
  // Random-walk density tying velocities across an IMU gap [m/s/sqrt(s)]: loose, the legs
  // carry the motion there.
  double gap_velocity_random_walk = 0.3;
  ImuNoiseOptions imu;
  MarginalizationOptions marginalization;

  // The fields for datasets/options_io.h (YAML, --set, the options record).
  template <typename Visitor>
  void VisitFields(Visitor& v) {
    v.Field("window_nodes", window_nodes, "nodes kept in the window (>= 2)");
    v.Field("keep_history", keep_history, "keep marginalised states for SolveBatch");
    v.Field("max_iterations", max_iterations, "solver iterations per window solve");
    v.Field("max_solver_time_s", max_solver_time_s, "time budget per window solve [s]");
    v.Enum("linear_solver", linear_solver,
           {{"dense_schur", ceres::DENSE_SCHUR}, {"sparse_schur", ceres::SPARSE_SCHUR},
            {"sparse_normal_cholesky", ceres::SPARSE_NORMAL_CHOLESKY},
            {"dense_normal_cholesky", ceres::DENSE_NORMAL_CHOLESKY}, {"dense_qr", ceres::DENSE_QR},
            {"iterative_schur", ceres::ITERATIVE_SCHUR}, {"cgnr", ceres::CGNR}},
           "Ceres linear solver of the window");
    v.Field("batch_max_iterations", batch_max_iterations, "solver iterations of SolveBatch");
    v.Enum("leg_loss", leg_loss, {{"none", Loss::kNone}, {"huber", Loss::kHuber}, {"cauchy", Loss::kCauchy}},
           "robust loss on the leg factors");
    v.Field("leg_loss_scale", leg_loss_scale, "robust loss scale [sigma]");
    v.Field("gap_velocity_random_walk", gap_velocity_random_walk, "velocity random walk across an IMU gap [m/s/sqrt(s)]");
    v.Group("imu", imu);
    v.Group("marginalization", marginalization);
  }

  bool IsValid(std::string* error) const;
};

// State of one node.
struct NodeState {
  int64_t t_ns = 0;
  Rigid3d T_w_b;
  Eigen::Vector3d v_w_b = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();
};

struct WindowSolveSummary {
  double solve_time_s = 0.0;         // Ceres Solve wall time
  double marginalization_time_s = 0.0;
  int iterations = 0;
  bool hit_time_limit = false;       // stopped by max_solver_time_s
  bool usable = true;                // Ceres returned a usable solution
  double initial_cost = 0.0;
  double final_cost = 0.0;
  std::string message;
};

class SlidingWindowSmoother {
 public:
  explicit SlidingWindowSmoother(const SlidingWindowOptions& options = {});
  SlidingWindowSmoother(const SlidingWindowSmoother&) = delete;
  SlidingWindowSmoother& operator=(const SlidingWindowSmoother&) = delete;

  // Clears everything and starts the graph with node 0 at `start`, with Gaussian priors on
  // its pose ([dp; dphi] sqrt information) and speed-bias block.
  void Initialize(const NodeState& start, const Matrix6d& pose_sqrt_information,
                  const Matrix9d& speed_bias_sqrt_information);
  bool initialized() const { return !nodes_.empty(); }

  // Appends a node after the newest, joined to it by `imu` (integrated over exactly the
  // interval between the two stamps) or, with imu == nullptr, by the gap factor. `guess`
  // initialises the new node. Returns the node's id (ids increase from 0).
  int64_t AddNode(const NodeState& guess, std::shared_ptr<const ImuPreintegration> imu);

  // A new foothold at p_w_f (initial guess) for foot `leg`; returns its id.
  int64_t AddFoothold(int leg, const Eigen::Vector3d& p_w_f);
  // The foothold is observed no more (liftoff or slip release).
  void CloseFoothold(int64_t foothold_id);
  // Leg-kinematics observation of foothold `foothold_id` from the newest node.
  void AddLegObservation(int64_t foothold_id, const LegKinematicsMeasurement& measurement,
                         const Eigen::Vector3d& d_roll_w);

  // A factor between the two newest nodes' poses (e.g. the relative attitude), owned here.
  void AddFactorBetweenNewestPoses(ceres::CostFunction* cost);

  // Blocks that outlive the window and are never marginalised: calibration (T_b_c, the
  // camera time offset td) and map landmarks (marker poses). Owned by the caller, which
  // must keep them alive as long as the smoother; manifold nullptr = Euclidean.
  void AddStaticBlock(double* block, int ambient_size, const ceres::Manifold* manifold = nullptr);
  // A factor (owned here) on window blocks (newest_pose_block(), node blocks still in the
  // window, open footholds) and static blocks, e.g. a marker-corner reprojection residual
  // over [pose, T_b_c, td, marker]. It is folded into the prior with the oldest node it
  // touches; static blocks stay in the prior.
  void AddFactor(ceres::CostFunction* cost, const ceres::LossFunction* loss, const std::vector<double*>& blocks);
  double* newest_pose_block() { return nodes_.back()->pose; }
  // The robust loss of the leg factors (options' leg_loss), for leg factors added through
  // AddFactor; nullptr for none.
  const ceres::LossFunction* leg_loss() const { return leg_loss_.get(); }
  double* newest_speed_bias_block() { return nodes_.back()->speed_bias; }

  // Solves the window, then marginalises the nodes beyond window_nodes.
  WindowSolveSummary Solve();
  // Batch mode (keep_history): solves all nodes ever added jointly.
  WindowSolveSummary SolveBatch();

  const SlidingWindowOptions& options() const { return options_; }
  NodeState newest() const;
  int64_t newest_id() const;
  size_t num_window_nodes() const { return nodes_.size(); }
  size_t num_open_footholds() const;
  // False once a foothold is closed or was marginalised (its foot must start a new one).
  bool IsFootholdOpen(int64_t foothold_id) const;
  size_t num_footholds() const { return footholds_.size(); }
  // Every node (archived and in the window) in time order; the window's only without history.
  std::vector<NodeState> AllNodes() const;
  // Whitened residual norm of the newest node's observation of a foothold (after a solve);
  // nullopt when there is none.
  std::optional<double> NewestLegResidualNorm(int64_t foothold_id) const;
  // Marginal covariance of the newest pose, [dp; dphi] in the manifold's tangent (W, B), by
  // ceres::Covariance on the window. nullopt if it could not be computed.
  std::optional<Matrix6d> NewestPoseCovariance();

 private:
  struct Node {
    int64_t id = 0;
    int64_t t_ns = 0;
    double pose[kPoseSize];
    double speed_bias[kSpeedBiasSize];
  };
  struct Foothold {
    int64_t id = 0;
    int leg = 0;
    bool open = true;
    int64_t last_node_id = -1;  // newest node observing it
    double p_w_f[kFootholdSize];
  };
  // A factor and the blocks it joins; `loss` applies to leg factors.
  struct Factor {
    std::shared_ptr<ceres::CostFunction> cost;
    const ceres::LossFunction* loss = nullptr;
    std::vector<double*> blocks;
    int64_t foothold_id = -1;    // for leg factors
    int64_t node_id = -1;        // for leg factors: the observing node
    bool marginal_prior = false;  // the marginalisation prior (left out of SolveBatch)
    std::shared_ptr<const ImuPreintegration> imu;  // for IMU factors (re-linearised on bias change)
  };

  void AddFactors(ceres::Problem* problem, const std::vector<Factor>& factors, bool skip_marginal_prior);
  void SetManifolds(ceres::Problem* problem);
  void RelinearizeImuFactors();
  WindowSolveSummary RunSolver(ceres::Problem* problem, const ceres::Solver::Options& options);
  void MarginalizeOldest();
  NodeState StateOf(const Node& node) const;
  Foothold* FindFoothold(int64_t id) const;

  SlidingWindowOptions options_;
  PoseManifold pose_manifold_;
  std::unique_ptr<ceres::LossFunction> leg_loss_;
  std::deque<std::unique_ptr<Node>> nodes_;
  std::deque<std::unique_ptr<Foothold>> footholds_;
  std::vector<Factor> factors_;
  std::shared_ptr<const MarginalizationPrior> prior_;
  int64_t next_node_id_ = 0;
  int64_t next_foothold_id_ = 0;
  struct StaticBlock {
    double* block = nullptr;
    int size = 0;
    const ceres::Manifold* manifold = nullptr;
  };
  std::vector<StaticBlock> static_blocks_;
  // keep_history archive
  std::vector<std::unique_ptr<Node>> archived_nodes_;
  std::vector<std::unique_ptr<Foothold>> archived_footholds_;
  std::vector<Factor> archived_factors_;
};

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_SLIDING_WINDOW_SMOOTHER_H_
