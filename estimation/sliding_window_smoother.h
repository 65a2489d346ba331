// The factor graph behind fused_leg_imu and batch_leg_imu, and behind any front end that
// adds to it: nodes (T_w_b, v_w_b, biases) at a fixed rate joined by IMU preintegration
// factors (Forster et al. 2017) or a random-walk bridge, landmarks (Euclidean blocks open
// from their creation until closed, e.g. a foothold from touchdown to liftoff)
// tied to the nodes by the front ends' factors, and a Gaussian prior that carries what the
// window has forgotten. The smoother knows blocks and factors only; what a landmark or a
// factor means is its front end's business.
//
// Sliding window: after each solve, nodes beyond `window_nodes` are marginalised oldest
// first by Schur complement into the prior (Sibley et al. 2010; Leutenegger et al., OKVIS,
// 2015; Qin et al., VINS-Mono, 2018), together with the landmarks no later node observes.
// The graph stays small and the solve time flat however long the robot walks.
//
// Batch: with keep_history the marginalised nodes, landmarks and factors are archived
// (their states frozen at their last window estimate, which is a good starting point), and
// SolveBatch() re-solves everything jointly without the marginal priors — full smoothing,
// the accuracy reference for the window.
//
// The state layout is state_blocks.h's; the problem is rebuilt from the factor list at each
// solve (cheap at this size) so that blocks and factors can come and go freely. Factors
// enter the problem, and are folded into the prior, in the order they were added, which
// fixes the floating-point result.
#ifndef FREEDOG_ESTIMATION_SLIDING_WINDOW_SMOOTHER_H_
#define FREEDOG_ESTIMATION_SLIDING_WINDOW_SMOOTHER_H_

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include <ceres/ceres.h>
#include <Eigen/Core>

#include "estimation/imu_preintegration.h"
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
  // The smoother does not apply it: the leg front end makes the loss (MakeRobustLoss) and
  // passes it with its factors. Kept here so the fused options keep their layout.
  enum class Loss { kNone, kHuber, kCauchy };
  Loss leg_loss = Loss::kHuber;
  double leg_loss_scale = 3.0;
  // Random-walk density tying velocities across an IMU gap [m/s/sqrt(s)]: loose, the legs
  // carry the motion there.
  double gap_velocity_random_walk = 0.3;
  ImuNoiseOptions imu;
  MarginalizationOptions marginalization;
  // First-estimate Jacobians (first_estimate_jacobians.h): every factor's Jacobians with
  // respect to a node or landmark held by the marginal prior are evaluated at that state's
  // value when it entered the prior, and the prior is expressed about the same point, so
  // that the four directions legs and IMU cannot observe (translation, yaw about the
  // vertical) stay free of information: relinearised, a gauge-free test window's prior gains
  // yaw information of 2.6e-4 of its largest eigenvalue in 6 s, with them 7e-12 (round-off).
  // On the simulated walks the leak is small against the real information (the 10-minute
  // walk's NEES moved by under 1 %: its overconfidence comes from the legs' systematic
  // errors, docs/architecture.md). Static blocks (calibration) are gauge-free and always
  // relinearised.
  bool first_estimate_jacobians = true;

  // The fields for datasets/options_io.h (YAML, --set, the options record).
  template <typename Visitor>
  void VisitFields(Visitor& v) {
    v.Field("window_nodes", window_nodes, "nodes kept in the window (>= 2)");
    v.Field("keep_history", keep_history, "keep marginalised states for SolveBatch");
    v.Field("max_iterations", max_iterations, "solver iterations per window solve");
    v.Field("max_solver_time_s", max_solver_time_s, "time budget per window solve [s]");
    v.Enum("linear_solver", linear_solver,
           {{"dense_schur", ceres::DENSE_SCHUR},
            {"sparse_schur", ceres::SPARSE_SCHUR},
            {"sparse_normal_cholesky", ceres::SPARSE_NORMAL_CHOLESKY},
            {"dense_normal_cholesky", ceres::DENSE_NORMAL_CHOLESKY},
            {"dense_qr", ceres::DENSE_QR},
            {"iterative_schur", ceres::ITERATIVE_SCHUR},
            {"cgnr", ceres::CGNR}},
           "Ceres linear solver of the window");
    v.Field("batch_max_iterations", batch_max_iterations, "solver iterations of SolveBatch");
    v.Enum("leg_loss", leg_loss, {{"none", Loss::kNone}, {"huber", Loss::kHuber}, {"cauchy", Loss::kCauchy}},
           "robust loss on the leg factors");
    v.Field("leg_loss_scale", leg_loss_scale, "robust loss scale [sigma]");
    v.Field("gap_velocity_random_walk", gap_velocity_random_walk,
            "velocity random walk across an IMU gap [m/s/sqrt(s)]");
    v.Group("imu", imu);
    v.Group("marginalization", marginalization);
    v.Field("first_estimate_jacobians", first_estimate_jacobians,
            "linearise the marginal prior's states at their first estimate");
  }

  bool IsValid(std::string* error) const;
};

// The loss `loss` at `scale` (whitened units); nullptr for kNone.
std::unique_ptr<ceres::LossFunction> MakeRobustLoss(SlidingWindowOptions::Loss loss, double scale);

// State of one node.
struct NodeState {
  int64_t t_ns = 0;
  Rigid3d T_w_b;
  Eigen::Vector3d v_w_b = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();
};

struct WindowSolveSummary {
  double solve_time_s = 0.0;  // Ceres Solve wall time
  double marginalization_time_s = 0.0;
  int iterations = 0;
  bool hit_time_limit = false;  // stopped by max_solver_time_s
  bool usable = true;           // Ceres returned a usable solution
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

  // A factor between the two newest nodes' poses (e.g. the relative attitude), owned here.
  void AddFactorBetweenNewestPoses(ceres::CostFunction* cost);

  // Blocks that outlive the window and are never marginalised: calibration (T_b_c, the
  // camera time offset td) and map landmarks (marker poses). Owned by the caller, which
  // must keep them alive as long as the smoother; manifold nullptr = Euclidean.
  void AddStaticBlock(double* block, int ambient_size, const ceres::Manifold* manifold = nullptr);
  // Holds a static block at its value in the solves (and lets it go again): a calibration
  // frozen while the motion does not excite it, a surveyed marker, fixed intrinsics. Its
  // factors still enter the marginal prior, so the information is kept for later.
  void SetStaticBlockConstant(const double* block, bool constant);
  bool IsStaticBlockConstant(const double* block) const;

  // A landmark: a Euclidean block of `size` values (copied from `initial`), owned here, open
  // until CloseLandmark. Observed by factors through AddFactor's landmark_ids; marginalised
  // with the last node that observed it. Returns its id (ids increase from 0).
  int64_t AddLandmark(const double* initial, int size);
  // The landmark is observed no more (e.g. the foot lifted off, or slipped).
  void CloseLandmark(int64_t landmark_id);
  // False once a landmark is closed or was marginalised (its observer must start a new one).
  bool IsLandmarkOpen(int64_t landmark_id) const;
  // The landmark's current value (size values); nullptr once marginalised.
  const double* landmark(int64_t landmark_id) const;
  // Landmarks in the window, open or closed (a closed one stays until it is marginalised).
  size_t num_landmarks() const { return landmarks_.size(); }
  size_t num_open_landmarks() const;

  // A factor (owned here) on `blocks` — window blocks (newest_pose_block(), node blocks still
  // in the window) and static blocks — followed by the blocks of the open landmarks
  // `landmark_ids`, in that order: e.g. a leg-kinematics residual over [pose, foothold] or a
  // marker-corner reprojection residual over [pose, T_b_c, td, marker]. The landmarks count
  // as observed by the newest node. The factor is folded into the prior with the oldest node
  // it touches; static blocks stay in the prior. `loss` (nullptr: none) belongs to the
  // caller and must outlive the smoother. Returns the factor's id (ids increase from 0).
  int64_t AddFactor(ceres::CostFunction* cost, const ceres::LossFunction* loss,
                    const std::vector<double*>& blocks, const std::vector<int64_t>& landmark_ids = {});
  // Removes a factor that is still in the window (e.g. a temporary hold on a static block);
  // false when it was folded into the prior already or never existed.
  bool RemoveFactor(int64_t factor_id);
  double* newest_pose_block() { return nodes_.back()->pose; }
  // The two window nodes whose interval holds t (t_a <= t < t_b; t equal to the newest
  // node's stamp takes the last interval), for a measurement taken between nodes (a camera
  // image, whose pose is interpolated). nullopt when t is outside the window's span.
  struct PoseBracket {
    int64_t t_a_ns = 0, t_b_ns = 0;
    double* pose_a = nullptr;
    double* pose_b = nullptr;
  };
  std::optional<PoseBracket> Bracket(int64_t t_ns) const;
  // The window node stamped t_ns, if any.
  std::optional<NodeState> NodeAt(int64_t t_ns) const;
  int64_t oldest_t_ns() const { return nodes_.empty() ? 0 : nodes_.front()->t_ns; }
  double* newest_speed_bias_block() { return nodes_.back()->speed_bias; }
  // Whitened residual norm of a factor at the current estimate (after a solve: at the
  // optimum), e.g. of the newest node's observation of a landmark; nullopt once the factor
  // was folded into the prior, or when it does not evaluate.
  std::optional<double> ResidualNorm(int64_t factor_id) const;

  // Solves the window, then marginalises the nodes beyond window_nodes.
  WindowSolveSummary Solve();
  // Batch mode (keep_history): solves all nodes ever added jointly.
  WindowSolveSummary SolveBatch();

  const SlidingWindowOptions& options() const { return options_; }
  NodeState newest() const;
  int64_t newest_id() const;
  size_t num_window_nodes() const { return nodes_.size(); }
  // Every node (archived and in the window) in time order; the window's only without history.
  std::vector<NodeState> AllNodes() const;
  // Marginal covariance of the newest pose, [dp; dphi] in the manifold's tangent (W, B), by
  // ceres::Covariance on the window. nullopt if it could not be computed.
  std::optional<Matrix6d> NewestPoseCovariance();
  // Joint marginal covariance of static blocks (in their tangent spaces, in the order given)
  // on the window with its prior: what everything seen so far says about a calibration.
  // Blocks held constant or touched by no factor are refused (nullopt). The factors
  // `skip_factor_ids` are left out (a temporary hold, which is no information).
  std::optional<Eigen::MatrixXd> StaticBlockCovariance(const std::vector<const double*>& blocks,
                                                       const std::vector<int64_t>& skip_factor_ids = {});
  // The information the window's own factors (not the marginal prior, nor factors on static
  // blocks only, i.e. their priors) give static blocks, every other block of the window
  // eliminated by Schur complement: H_cc - H_cx H_xx^-1 H_xc in the blocks' tangent spaces, in
  // the order given (a block no factor touches contributes zero rows). What the recent motion
  // alone makes observable; the window's gauge directions (position and yaw are not seen by
  // legs and IMU) are left free, so information that needs them to be known is not counted.
  std::optional<Eigen::MatrixXd> RecentStaticInformation(const std::vector<const double*>& blocks);
  // The marginal prior left by the last marginalisation (nullptr before the first); its
  // linearization_point() holds the first estimates with first_estimate_jacobians.
  std::shared_ptr<const MarginalizationPrior> marginal_prior() const { return prior_; }

 private:
  struct Node {
    int64_t id = 0;
    int64_t t_ns = 0;
    double pose[kPoseSize];
    double speed_bias[kSpeedBiasSize];
  };
  struct Landmark {
    int64_t id = 0;
    bool open = true;
    int64_t last_node_id = -1;  // newest node observing it
    std::vector<double> value;
  };
  // A factor and the blocks it joins.
  struct Factor {
    std::shared_ptr<ceres::CostFunction> cost;
    const ceres::LossFunction* loss = nullptr;  // not owned
    std::vector<double*> blocks;
    int64_t id = -1;                               // AddFactor's id; -1 for the smoother's own factors
    bool marginal_prior = false;                   // the marginalisation prior (left out of SolveBatch)
    std::shared_ptr<const ImuPreintegration> imu;  // for IMU factors (re-linearised on bias change)
  };

  // Adds the factors to the problem; with `wrappers` (and first_estimate_jacobians) a factor
  // touching a block with a first estimate enters wrapped (owned by *wrappers, which must
  // outlive the problem's use).
  void AddFactors(ceres::Problem* problem, const std::vector<Factor>& factors, bool skip_marginal_prior,
                  std::vector<std::unique_ptr<ceres::CostFunction>>* wrappers = nullptr);
  // The factor's cost with first-estimate Jacobians, or nullptr when none of its blocks has one.
  std::unique_ptr<ceres::CostFunction> WithFirstEstimates(const Factor& factor) const;
  // After a marginalisation: the dropped blocks forget their first estimates, the prior's
  // node and landmark blocks without one take their current value.
  void UpdateFirstEstimates(const std::unordered_set<const double*>& dropped);
  void SetManifolds(ceres::Problem* problem);
  void RelinearizeImuFactors();
  WindowSolveSummary RunSolver(ceres::Problem* problem, const ceres::Solver::Options& options);
  void MarginalizeOldest();
  NodeState StateOf(const Node& node) const;
  Landmark* FindLandmark(int64_t id) const;

  SlidingWindowOptions options_;
  PoseManifold pose_manifold_;
  std::deque<std::unique_ptr<Node>> nodes_;
  std::deque<std::unique_ptr<Landmark>> landmarks_;  // in the order they were added
  std::vector<Factor> factors_;
  std::shared_ptr<const MarginalizationPrior> prior_;
  int64_t next_node_id_ = 0;
  int64_t next_landmark_id_ = 0;
  int64_t next_factor_id_ = 0;
  struct StaticBlock {
    double* block = nullptr;
    int size = 0;
    const ceres::Manifold* manifold = nullptr;
    bool constant = false;
  };
  void SetConstantStaticBlocks(ceres::Problem* problem) const;
  const StaticBlock* FindStatic(const double* block) const;
  bool IsStatic(const double* block) const { return FindStatic(block) != nullptr; }
  std::vector<StaticBlock> static_blocks_;
  // First estimates of the node and landmark blocks the marginal prior holds.
  struct FirstEstimate {
    std::vector<double> value;
    const ceres::Manifold* manifold = nullptr;
  };
  std::unordered_map<const double*, FirstEstimate> first_estimates_;
  // keep_history archive
  std::vector<std::unique_ptr<Node>> archived_nodes_;
  std::vector<std::unique_ptr<Landmark>> archived_landmarks_;
  std::vector<Factor> archived_factors_;
};

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_SLIDING_WINDOW_SMOOTHER_H_
