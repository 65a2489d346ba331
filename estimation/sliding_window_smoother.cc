#include "estimation/sliding_window_smoother.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <unordered_set>

#include <Eigen/Cholesky>
#include <Eigen/SparseCore>

#include "estimation/first_estimate_jacobians.h"
#include "estimation/imu_factor.h"

namespace freedog {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

ceres::Problem::Options ProblemOptions() {
  // The smoother owns every factor (they outlive a solve and move into the prior); the
  // problem only borrows them.
  ceres::Problem::Options o;
  o.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  o.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  o.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  o.enable_fast_removal = false;
  return o;
}

// Re-linearise an IMU factor when the bias estimate has left the region where Forster's
// first-order bias correction is accurate (his §VI-A; VINS-Mono uses the same test).
constexpr double kRelinearizeGyroBias = 2e-3;   // rad/s
constexpr double kRelinearizeAccelBias = 0.05;  // m/s^2

}  // namespace

bool SlidingWindowOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (window_nodes < 2) return fail("window_nodes must be >= 2");
  if (max_iterations < 1 || batch_max_iterations < 1) return fail("iteration limits must be >= 1");
  if (!(max_solver_time_s > 0.0)) return fail("max_solver_time_s must be > 0");
  if (!(leg_loss_scale > 0.0)) return fail("leg_loss_scale must be > 0");
  if (!(gap_velocity_random_walk > 0.0)) return fail("gap_velocity_random_walk must be > 0");
  if (!imu.IsValid(error)) return false;
  return true;
}

std::unique_ptr<ceres::LossFunction> MakeRobustLoss(SlidingWindowOptions::Loss loss, double scale) {
  switch (loss) {
    case SlidingWindowOptions::Loss::kNone:
      break;
    case SlidingWindowOptions::Loss::kHuber:
      return std::make_unique<ceres::HuberLoss>(scale);
    case SlidingWindowOptions::Loss::kCauchy:
      return std::make_unique<ceres::CauchyLoss>(scale);
  }
  return nullptr;
}

SlidingWindowSmoother::SlidingWindowSmoother(const SlidingWindowOptions& options) : options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument("SlidingWindowOptions: " + error);
}

void SlidingWindowSmoother::Initialize(const NodeState& start, const Matrix6d& pose_sqrt_information,
                                       const Matrix9d& speed_bias_sqrt_information) {
  nodes_.clear();
  landmarks_.clear();
  factors_.clear();
  prior_.reset();
  first_estimates_.clear();
  archived_nodes_.clear();
  archived_landmarks_.clear();
  archived_factors_.clear();
  next_node_id_ = 0;
  next_landmark_id_ = 0;
  next_factor_id_ = 0;

  auto node = std::make_unique<Node>();
  node->id = next_node_id_++;
  node->t_ns = start.t_ns;
  SetPoseBlock(start.T_w_b, node->pose);
  Eigen::Map<Vector9d> sb(node->speed_bias);
  sb << start.v_w_b, start.gyro_bias, start.accel_bias;

  Factor pose_prior;
  pose_prior.cost.reset(MakePosePriorFactor(start.T_w_b, pose_sqrt_information));
  pose_prior.blocks = {node->pose};
  factors_.push_back(pose_prior);
  Factor sb_prior;
  sb_prior.cost.reset(MakeSpeedBiasPriorFactor(Vector9d(sb), speed_bias_sqrt_information));
  sb_prior.blocks = {node->speed_bias};
  factors_.push_back(sb_prior);
  nodes_.push_back(std::move(node));
}

int64_t SlidingWindowSmoother::AddNode(const NodeState& guess, std::shared_ptr<const ImuPreintegration> imu) {
  if (nodes_.empty()) throw std::logic_error("SlidingWindowSmoother::AddNode before Initialize");
  Node& prev = *nodes_.back();
  if (guess.t_ns <= prev.t_ns)
    throw std::invalid_argument("SlidingWindowSmoother::AddNode: time must increase");
  auto node = std::make_unique<Node>();
  node->id = next_node_id_++;
  node->t_ns = guess.t_ns;
  SetPoseBlock(guess.T_w_b, node->pose);
  Eigen::Map<Vector9d>(node->speed_bias) << guess.v_w_b, guess.gyro_bias, guess.accel_bias;

  Factor f;
  if (imu) {
    f.cost.reset(MakeImuFactor(imu));
    f.imu = std::move(imu);
    f.blocks = {prev.pose, prev.speed_bias, node->pose, node->speed_bias};
  } else {
    const double dt = 1e-9 * static_cast<double>(guess.t_ns - prev.t_ns);
    f.cost.reset(MakeImuGapFactor(dt, options_.gap_velocity_random_walk, options_.imu.gyro_bias_random_walk,
                                  options_.imu.accel_bias_random_walk));
    f.blocks = {prev.speed_bias, node->speed_bias};
  }
  factors_.push_back(std::move(f));
  nodes_.push_back(std::move(node));
  return nodes_.back()->id;
}

int64_t SlidingWindowSmoother::AddLandmark(const double* initial, int size) {
  if (!initial || size < 1) throw std::invalid_argument("SlidingWindowSmoother::AddLandmark: bad landmark");
  auto l = std::make_unique<Landmark>();
  l->id = next_landmark_id_++;
  l->value.assign(initial, initial + size);
  landmarks_.push_back(std::move(l));
  return landmarks_.back()->id;
}

SlidingWindowSmoother::Landmark* SlidingWindowSmoother::FindLandmark(int64_t id) const {
  for (const auto& l : landmarks_) {
    if (l->id == id) return l.get();
  }
  return nullptr;
}

void SlidingWindowSmoother::CloseLandmark(int64_t landmark_id) {
  if (Landmark* l = FindLandmark(landmark_id)) l->open = false;
}

bool SlidingWindowSmoother::IsLandmarkOpen(int64_t landmark_id) const {
  const Landmark* l = FindLandmark(landmark_id);
  return l != nullptr && l->open;
}

const double* SlidingWindowSmoother::landmark(int64_t landmark_id) const {
  const Landmark* l = FindLandmark(landmark_id);
  return l ? l->value.data() : nullptr;
}

size_t SlidingWindowSmoother::num_open_landmarks() const {
  return static_cast<size_t>(
      std::count_if(landmarks_.begin(), landmarks_.end(), [](const auto& l) { return l->open; }));
}

void SlidingWindowSmoother::AddFactorBetweenNewestPoses(ceres::CostFunction* cost) {
  std::shared_ptr<ceres::CostFunction> owned(cost);
  if (nodes_.size() < 2) throw std::logic_error("SlidingWindowSmoother: fewer than two nodes");
  Node& prev = *nodes_[nodes_.size() - 2];
  Factor f;
  f.cost = std::move(owned);
  f.blocks = {prev.pose, nodes_.back()->pose};
  factors_.push_back(std::move(f));
}

void SlidingWindowSmoother::AddStaticBlock(double* block, int ambient_size, const ceres::Manifold* manifold) {
  if (!block || ambient_size < 1)
    throw std::invalid_argument("SlidingWindowSmoother::AddStaticBlock: bad block");
  static_blocks_.push_back({block, ambient_size, manifold});
}

const SlidingWindowSmoother::StaticBlock* SlidingWindowSmoother::FindStatic(const double* block) const {
  for (const StaticBlock& b : static_blocks_) {
    if (b.block == block) return &b;
  }
  return nullptr;
}

void SlidingWindowSmoother::SetStaticBlockConstant(const double* block, bool constant) {
  const StaticBlock* b = FindStatic(block);
  if (!b) throw std::invalid_argument("SlidingWindowSmoother::SetStaticBlockConstant: not a static block");
  const_cast<StaticBlock*>(b)->constant = constant;  // found in static_blocks_, which this owns
}

bool SlidingWindowSmoother::IsStaticBlockConstant(const double* block) const {
  const StaticBlock* b = FindStatic(block);
  return b && b->constant;
}

void SlidingWindowSmoother::SetConstantStaticBlocks(ceres::Problem* problem) const {
  for (const StaticBlock& b : static_blocks_) {
    if (b.constant && problem->HasParameterBlock(b.block)) problem->SetParameterBlockConstant(b.block);
  }
}

std::optional<SlidingWindowSmoother::PoseBracket> SlidingWindowSmoother::Bracket(int64_t t_ns) const {
  if (nodes_.size() < 2 || t_ns < nodes_.front()->t_ns || t_ns > nodes_.back()->t_ns) return std::nullopt;
  size_t k = 1;
  while (k + 1 < nodes_.size() && nodes_[k]->t_ns <= t_ns) ++k;
  return PoseBracket{nodes_[k - 1]->t_ns, nodes_[k]->t_ns, nodes_[k - 1]->pose, nodes_[k]->pose};
}

std::optional<NodeState> SlidingWindowSmoother::NodeAt(int64_t t_ns) const {
  for (const auto& n : nodes_) {
    if (n->t_ns == t_ns) return StateOf(*n);
  }
  return std::nullopt;
}

int64_t SlidingWindowSmoother::AddFactor(ceres::CostFunction* cost, const ceres::LossFunction* loss,
                                         const std::vector<double*>& blocks,
                                         const std::vector<int64_t>& landmark_ids) {
  std::shared_ptr<ceres::CostFunction> owned(cost);
  if (nodes_.empty()) throw std::logic_error("SlidingWindowSmoother::AddFactor before Initialize");
  Factor f;
  f.cost = std::move(owned);
  f.loss = loss;
  f.blocks = blocks;
  std::vector<Landmark*> observed;
  for (int64_t id : landmark_ids) {
    Landmark* l = FindLandmark(id);
    if (!l || !l->open) {
      throw std::invalid_argument("SlidingWindowSmoother::AddFactor: landmark " + std::to_string(id) +
                                  " is not open");
    }
    f.blocks.push_back(l->value.data());
    observed.push_back(l);
  }
  // The newest node observes the landmarks: they stay until that node is marginalised.
  for (Landmark* l : observed) l->last_node_id = nodes_.back()->id;
  f.id = next_factor_id_++;
  factors_.push_back(std::move(f));
  return factors_.back().id;
}

bool SlidingWindowSmoother::RemoveFactor(int64_t factor_id) {
  if (factor_id < 0) return false;
  const auto it =
      std::find_if(factors_.begin(), factors_.end(), [&](const Factor& f) { return f.id == factor_id; });
  if (it == factors_.end()) return false;
  factors_.erase(it);
  return true;
}

void SlidingWindowSmoother::AddFactors(ceres::Problem* problem, const std::vector<Factor>& factors,
                                       bool skip_marginal_prior,
                                       std::vector<std::unique_ptr<ceres::CostFunction>>* wrappers) {
  for (const Factor& f : factors) {
    if (skip_marginal_prior && f.marginal_prior) continue;
    ceres::CostFunction* cost = f.cost.get();
    if (wrappers != nullptr) {
      if (std::unique_ptr<ceres::CostFunction> wrapped = WithFirstEstimates(f)) {
        cost = wrapped.get();
        wrappers->push_back(std::move(wrapped));
      }
    }
    problem->AddResidualBlock(cost, const_cast<ceres::LossFunction*>(f.loss), f.blocks);
  }
}

std::unique_ptr<ceres::CostFunction> SlidingWindowSmoother::WithFirstEstimates(const Factor& f) const {
  // The marginal prior's Jacobian is fixed already.
  if (!options_.first_estimate_jacobians || f.marginal_prior || first_estimates_.empty()) return nullptr;
  std::vector<const double*> at(f.blocks.size(), nullptr);
  std::vector<const ceres::Manifold*> manifolds(f.blocks.size(), nullptr);
  bool any = false;
  for (size_t k = 0; k < f.blocks.size(); ++k) {
    const auto it = first_estimates_.find(f.blocks[k]);
    if (it == first_estimates_.end()) continue;
    at[k] = it->second.value.data();
    manifolds[k] = it->second.manifold;
    any = true;
  }
  if (!any) return nullptr;
  return std::make_unique<FirstEstimateCostFunction>(f.cost.get(), std::move(at), std::move(manifolds));
}

void SlidingWindowSmoother::UpdateFirstEstimates(const std::unordered_set<const double*>& dropped) {
  for (const double* b : dropped) first_estimates_.erase(b);
  if (!options_.first_estimate_jacobians || !prior_) return;
  for (double* b : prior_->blocks()) {
    if (first_estimates_.count(b) > 0) continue;
    FirstEstimate e;
    for (const auto& n : nodes_) {
      if (b == n->pose) {
        e.value.assign(b, b + kPoseSize);
        e.manifold = &pose_manifold_;
      } else if (b == n->speed_bias) {
        e.value.assign(b, b + kSpeedBiasSize);
      }
    }
    for (const auto& l : landmarks_) {
      if (b == l->value.data()) e.value = l->value;
    }
    // Static blocks (calibration) are left out: the unobservable directions do not move them.
    if (!e.value.empty()) first_estimates_.emplace(b, std::move(e));
  }
}

void SlidingWindowSmoother::SetManifolds(ceres::Problem* problem) {
  auto set = [&](Node& n) {
    if (problem->HasParameterBlock(n.pose)) problem->SetManifold(n.pose, &pose_manifold_);
  };
  for (const auto& n : archived_nodes_) set(*n);
  for (const auto& n : nodes_) set(*n);
  for (const StaticBlock& b : static_blocks_) {
    if (b.manifold && problem->HasParameterBlock(b.block)) {
      problem->SetManifold(b.block, const_cast<ceres::Manifold*>(b.manifold));
    }
  }
}

void SlidingWindowSmoother::RelinearizeImuFactors() {
  for (Factor& f : factors_) {
    if (!f.imu) continue;
    const Eigen::Map<const Vector9d> sb(f.blocks[1]);
    const Eigen::Vector3d bg = sb.segment<3>(3);
    const Eigen::Vector3d ba = sb.segment<3>(6);
    if ((bg - f.imu->linearization_gyro_bias()).norm() < kRelinearizeGyroBias &&
        (ba - f.imu->linearization_accel_bias()).norm() < kRelinearizeAccelBias) {
      continue;
    }
    auto copy = std::make_shared<ImuPreintegration>(*f.imu);
    copy->Repropagate(bg, ba);
    f.imu = copy;
    f.cost.reset(MakeImuFactor(f.imu));
  }
}

WindowSolveSummary SlidingWindowSmoother::RunSolver(ceres::Problem* problem,
                                                    const ceres::Solver::Options& options) {
  ceres::Solver::Summary summary;
  const Clock::time_point start = Clock::now();
  ceres::Solve(options, problem, &summary);
  WindowSolveSummary out;
  out.solve_time_s = Seconds(Clock::now() - start);
  out.iterations = static_cast<int>(summary.iterations.size());
  out.usable = summary.IsSolutionUsable();
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  out.message = summary.message;
  out.hit_time_limit =
      summary.termination_type == ceres::NO_CONVERGENCE && summary.message.find("time") != std::string::npos;
  return out;
}

WindowSolveSummary SlidingWindowSmoother::Solve() {
  if (nodes_.empty()) throw std::logic_error("SlidingWindowSmoother::Solve before Initialize");
  RelinearizeImuFactors();
  std::vector<std::unique_ptr<ceres::CostFunction>> wrappers;  // outlive the problem
  ceres::Problem problem(ProblemOptions());
  AddFactors(&problem, factors_, false, &wrappers);
  SetManifolds(&problem);
  SetConstantStaticBlocks(&problem);
  ceres::Solver::Options options;
  options.linear_solver_type = options_.linear_solver;
  options.max_num_iterations = options_.max_iterations;
  options.max_solver_time_in_seconds = options_.max_solver_time_s;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  WindowSolveSummary summary = RunSolver(&problem, options);

  const Clock::time_point start = Clock::now();
  while (static_cast<int>(nodes_.size()) > options_.window_nodes) MarginalizeOldest();
  summary.marginalization_time_s = Seconds(Clock::now() - start);
  return summary;
}

WindowSolveSummary SlidingWindowSmoother::SolveBatch() {
  if (nodes_.empty()) throw std::logic_error("SlidingWindowSmoother::SolveBatch before Initialize");
  RelinearizeImuFactors();
  ceres::Problem problem(ProblemOptions());
  AddFactors(&problem, archived_factors_, true);
  AddFactors(&problem, factors_, true);
  SetManifolds(&problem);
  SetConstantStaticBlocks(&problem);
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  options.max_num_iterations = options_.batch_max_iterations;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  return RunSolver(&problem, options);
}

void SlidingWindowSmoother::MarginalizeOldest() {
  std::unique_ptr<Node> oldest = std::move(nodes_.front());
  nodes_.pop_front();

  // Landmarks no later node observes go with the node.
  std::unordered_set<const double*> drop = {oldest->pose, oldest->speed_bias};
  std::vector<double*> marginalize = {oldest->pose, oldest->speed_bias};
  for (const auto& l : landmarks_) {
    if (l->last_node_id <= oldest->id) {
      drop.insert(l->value.data());
      marginalize.push_back(l->value.data());
    }
  }

  Marginalizer marginalizer(options_.marginalization);
  std::unordered_set<const double*> declared;
  auto declare = [&](double* block) {
    if (!declared.insert(block).second) return;
    for (const auto& n : nodes_) {
      if (block == n->pose) return marginalizer.AddParameterBlock(block, kPoseSize, &pose_manifold_);
      if (block == n->speed_bias) return marginalizer.AddParameterBlock(block, kSpeedBiasSize);
    }
    if (block == oldest->pose) return marginalizer.AddParameterBlock(block, kPoseSize, &pose_manifold_);
    if (block == oldest->speed_bias) return marginalizer.AddParameterBlock(block, kSpeedBiasSize);
    for (const StaticBlock& b : static_blocks_) {
      if (block == b.block) return marginalizer.AddParameterBlock(block, b.size, b.manifold);
    }
    for (const auto& l : landmarks_) {
      if (block == l->value.data())
        return marginalizer.AddParameterBlock(block, static_cast<int>(l->value.size()));
    }
    throw std::logic_error(
        "SlidingWindowSmoother: a factor joins a block that is no node, landmark or static block");
  };

  for (double* b : marginalize) declare(b);
  std::vector<Factor> kept;
  std::vector<Factor> folded;
  for (Factor& f : factors_) {
    const bool touches =
        std::any_of(f.blocks.begin(), f.blocks.end(), [&](const double* b) { return drop.count(b) > 0; });
    (touches ? folded : kept).push_back(std::move(f));
  }
  // With first-estimate Jacobians the folded factors are linearised where the window's
  // solves linearised them, and the new prior is expressed about the same points.
  std::vector<std::unique_ptr<ceres::CostFunction>> wrappers;
  for (const Factor& f : folded) {
    for (double* b : f.blocks) declare(b);
    std::unique_ptr<ceres::CostFunction> wrapped = WithFirstEstimates(f);
    marginalizer.AddResidualBlock(wrapped ? wrapped.get() : f.cost.get(), f.loss, f.blocks);
    if (wrapped) wrappers.push_back(std::move(wrapped));
  }
  if (options_.first_estimate_jacobians) {
    for (const auto& [block, first] : first_estimates_) {
      if (declared.count(block) > 0) marginalizer.SetLinearizationPoint(block, first.value.data());
    }
  }
  prior_ = marginalizer.Marginalize(marginalize);
  UpdateFirstEstimates(drop);

  factors_ = std::move(kept);
  if (prior_ && !prior_->blocks().empty()) {
    Factor p;
    p.cost.reset(prior_->MakeCostFunction());
    p.blocks = prior_->blocks();
    p.marginal_prior = true;
    factors_.push_back(std::move(p));
  }

  // Archive (batch) or forget what was marginalised.
  std::deque<std::unique_ptr<Landmark>> alive;
  for (auto& l : landmarks_) {
    if (drop.count(l->value.data())) {
      if (options_.keep_history) archived_landmarks_.push_back(std::move(l));
    } else {
      alive.push_back(std::move(l));
    }
  }
  landmarks_ = std::move(alive);
  if (options_.keep_history) {
    for (Factor& f : folded) {
      if (!f.marginal_prior) archived_factors_.push_back(std::move(f));
    }
    archived_nodes_.push_back(std::move(oldest));
  }
}

NodeState SlidingWindowSmoother::StateOf(const Node& node) const {
  NodeState s;
  s.t_ns = node.t_ns;
  s.T_w_b = PoseFromBlock(node.pose);
  const Eigen::Map<const Vector9d> sb(node.speed_bias);
  s.v_w_b = sb.head<3>();
  s.gyro_bias = sb.segment<3>(3);
  s.accel_bias = sb.tail<3>();
  return s;
}

NodeState SlidingWindowSmoother::newest() const {
  if (nodes_.empty()) throw std::logic_error("SlidingWindowSmoother::newest before Initialize");
  return StateOf(*nodes_.back());
}

int64_t SlidingWindowSmoother::newest_id() const { return nodes_.empty() ? -1 : nodes_.back()->id; }

std::vector<NodeState> SlidingWindowSmoother::AllNodes() const {
  std::vector<NodeState> out;
  out.reserve(archived_nodes_.size() + nodes_.size());
  for (const auto& n : archived_nodes_) out.push_back(StateOf(*n));
  for (const auto& n : nodes_) out.push_back(StateOf(*n));
  return out;
}

std::optional<double> SlidingWindowSmoother::ResidualNorm(int64_t factor_id) const {
  if (factor_id < 0) return std::nullopt;
  for (auto it = factors_.rbegin(); it != factors_.rend(); ++it) {
    if (it->id != factor_id) continue;
    Eigen::VectorXd r(it->cost->num_residuals());
    if (!it->cost->Evaluate(it->blocks.data(), r.data(), nullptr)) return std::nullopt;
    return r.norm();
  }
  return std::nullopt;
}

std::optional<Matrix6d> SlidingWindowSmoother::NewestPoseCovariance() {
  if (nodes_.empty()) return std::nullopt;
  std::vector<std::unique_ptr<ceres::CostFunction>> wrappers;  // outlive the problem
  ceres::Problem problem(ProblemOptions());
  AddFactors(&problem, factors_, false, &wrappers);
  SetManifolds(&problem);
  SetConstantStaticBlocks(&problem);
  double* pose = nodes_.back()->pose;
  if (!problem.HasParameterBlock(pose)) return std::nullopt;
  ceres::Covariance::Options options;
  options.algorithm_type = ceres::SPARSE_QR;
  options.num_threads = 1;
  ceres::Covariance covariance(options);
  const std::vector<std::pair<const double*, const double*>> blocks = {{pose, pose}};
  if (!covariance.Compute(blocks, &problem)) return std::nullopt;
  Eigen::Matrix<double, 6, 6, Eigen::RowMajor> C;
  if (!covariance.GetCovarianceBlockInTangentSpace(pose, pose, C.data())) return std::nullopt;
  if (!C.allFinite()) return std::nullopt;
  return Matrix6d(C);
}

std::optional<Eigen::MatrixXd> SlidingWindowSmoother::StaticBlockCovariance(
    const std::vector<const double*>& blocks, const std::vector<int64_t>& skip_factor_ids) {
  if (nodes_.empty() || blocks.empty()) return std::nullopt;
  std::vector<Factor> counted;
  for (const Factor& f : factors_) {
    if (std::find(skip_factor_ids.begin(), skip_factor_ids.end(), f.id) == skip_factor_ids.end() || f.id < 0)
      counted.push_back(f);
  }
  std::vector<std::unique_ptr<ceres::CostFunction>> wrappers;  // outlive the problem
  ceres::Problem problem(ProblemOptions());
  AddFactors(&problem, counted, false, &wrappers);
  SetManifolds(&problem);
  SetConstantStaticBlocks(&problem);
  std::vector<int> sizes;
  for (const double* b : blocks) {
    const StaticBlock* s = FindStatic(b);
    if (!s || s->constant || !problem.HasParameterBlock(const_cast<double*>(b))) return std::nullopt;
    sizes.push_back(s->manifold ? s->manifold->TangentSize() : s->size);
  }
  ceres::Covariance::Options options;
  options.algorithm_type = ceres::SPARSE_QR;
  options.num_threads = 1;
  ceres::Covariance covariance(options);
  if (!covariance.Compute(blocks, &problem)) return std::nullopt;
  int n = 0;
  for (int k : sizes) n += k;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> C(n, n);
  if (!covariance.GetCovarianceMatrixInTangentSpace(blocks, C.data()) || !C.allFinite()) return std::nullopt;
  return Eigen::MatrixXd(C);
}

std::optional<Eigen::MatrixXd> SlidingWindowSmoother::RecentStaticInformation(
    const std::vector<const double*>& blocks) {
  if (nodes_.empty() || blocks.empty()) return std::nullopt;
  // The window's own factors: the prior (the past) and the static blocks' own priors left out.
  std::vector<Factor> recent;
  for (const Factor& f : factors_) {
    if (f.marginal_prior) continue;
    if (std::all_of(f.blocks.begin(), f.blocks.end(), [&](const double* b) { return IsStatic(b); })) continue;
    recent.push_back(f);
  }
  ceres::Problem problem(ProblemOptions());
  AddFactors(&problem, recent, true);
  SetManifolds(&problem);
  // Columns: every free block of the window first, the asked-for blocks last; held static
  // blocks (intrinsics, surveyed markers) are left out, i.e. known.
  std::vector<double*> all;
  problem.GetParameterBlocks(&all);
  std::vector<double*> order;
  for (double* b : all) {
    const bool asked = std::find(blocks.begin(), blocks.end(), b) != blocks.end();
    const StaticBlock* s = FindStatic(b);
    if (!asked && !(s && s->constant)) order.push_back(b);
  }
  int n_x = 0;
  for (double* b : order) n_x += problem.ParameterBlockTangentSize(b);
  std::vector<int> offsets;
  int n_c = 0;
  std::vector<double*> asked_present;
  for (const double* b : blocks) {
    const StaticBlock* s = FindStatic(b);
    if (!s) return std::nullopt;
    offsets.push_back(n_c);
    n_c += s->manifold ? s->manifold->TangentSize() : s->size;
    if (problem.HasParameterBlock(const_cast<double*>(b))) asked_present.push_back(const_cast<double*>(b));
  }
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(n_c, n_c);
  if (asked_present.empty()) return info;
  for (double* b : asked_present) order.push_back(b);
  ceres::Problem::EvaluateOptions evaluate;
  evaluate.parameter_blocks = order;
  evaluate.num_threads = 1;
  ceres::CRSMatrix crs;
  if (!problem.Evaluate(evaluate, nullptr, nullptr, nullptr, &crs)) return std::nullopt;
  Eigen::SparseMatrix<double, Eigen::RowMajor> J(crs.num_rows, crs.num_cols);
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(crs.values.size());
  for (int r = 0; r < crs.num_rows; ++r) {
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) triplets.emplace_back(r, crs.cols[k], crs.values[k]);
  }
  J.setFromTriplets(triplets.begin(), triplets.end());
  const Eigen::MatrixXd H = Eigen::MatrixXd(J.transpose() * J);
  if (!H.allFinite()) return std::nullopt;
  const Eigen::MatrixXd S = InformationOnRows(H, n_x, static_cast<int>(H.rows()) - n_x);
  // Scatter into the asked order (blocks absent from the problem keep zero rows).
  int col = 0;
  std::vector<std::pair<int, int>> spans;  // (offset in info, size)
  for (size_t k = 0; k < blocks.size(); ++k) {
    if (!problem.HasParameterBlock(const_cast<double*>(blocks[k]))) continue;
    const int size = problem.ParameterBlockTangentSize(const_cast<double*>(blocks[k]));
    spans.emplace_back(offsets[k], size);
  }
  int row_src = 0;
  for (const auto& [ri, rs] : spans) {
    col = 0;
    for (const auto& [ci, cs] : spans) {
      info.block(ri, ci, rs, cs) = S.block(row_src, col, rs, cs);
      col += cs;
    }
    row_src += rs;
  }
  return info;
}

}  // namespace freedog
