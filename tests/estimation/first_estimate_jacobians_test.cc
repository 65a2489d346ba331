// First-estimate Jacobians (estimation/first_estimate_jacobians.h): the wrapper's Jacobians,
// and the unobservable directions of a legs + IMU window through many marginalisations.
#include "estimation/first_estimate_jacobians.h"

#include <array>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <random>
#include <vector>

#include <ceres/autodiff_cost_function.h>
#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "estimation/attitude_factor.h"
#include "estimation/leg_kinematics_factor.h"
#include "estimation/sliding_window_smoother.h"
#include "estimation/state_blocks.h"
#include "kinematics/gravity.h"
#include "kinematics/rotation.h"
#include "tests/estimation/jacobian_check.h"

namespace freedog {
namespace {

constexpr int64_t kNodeNs = 100000000;  // 10 Hz nodes
constexpr double kFootSigma = 0.004;    // the fused estimator's foot sigma [m]

Eigen::Quaterniond Yaw(double yaw) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
}

TEST(FirstEstimateJacobiansTest, JacobiansAreThoseAtTheFirstEstimate) {
  // A leg-kinematics factor over [pose, foothold] with a first estimate for the pose: the
  // residual is the cost's at the current blocks, the tangent Jacobians are the cost's at the
  // first estimate (for both blocks: the foothold's Jacobian depends on the rotation), checked
  // against central differences there (relative 1e-6, the step's truncation error).
  LegKinematicsMeasurement m;
  m.p_b_f = Eigen::Vector3d(0.1, 0.07, -0.14);
  m.sqrt_information = Eigen::Matrix3d::Identity() / kFootSigma;
  std::unique_ptr<ceres::CostFunction> cost(MakeLegKinematicsFactor(m));
  double first[kPoseSize], current[kPoseSize];
  SetPoseBlock(Rigid3d(Yaw(0.3), Eigen::Vector3d(0.5, -0.2, 0.01)), first);
  SetPoseBlock(Rigid3d(Yaw(0.45), Eigen::Vector3d(0.58, -0.1, 0.03)), current);
  double foothold[3] = {0.62, -0.1, -0.13};
  PoseManifold pose_manifold;
  const FirstEstimateCostFunction fej(cost.get(), {first, nullptr}, {&pose_manifold, nullptr});

  const double* at_current[] = {current, foothold};
  const double* at_first[] = {first, foothold};
  Eigen::Vector3d r_fej, r_cost, r_first;
  ASSERT_TRUE(fej.Evaluate(at_current, r_fej.data(), nullptr));
  ASSERT_TRUE(cost->Evaluate(at_current, r_cost.data(), nullptr));
  EXPECT_EQ(r_fej, r_cost);

  // Tangent Jacobians of the wrapper at the current point (ambient times PlusJacobian there).
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  RowMatrix J_pose(3, kPoseSize), J_foot(3, 3), plus(kPoseSize, 6);
  double* jacobians[] = {J_pose.data(), J_foot.data()};
  ASSERT_TRUE(fej.Evaluate(at_current, r_fej.data(), jacobians));
  EXPECT_EQ(r_fej, r_cost);
  ASSERT_TRUE(pose_manifold.PlusJacobian(current, plus.data()));
  const Eigen::MatrixXd J_pose_tangent = J_pose * plus;

  // Numerical tangent Jacobians of the plain cost at the first estimate.
  const JacobianCheck check = CheckJacobians(*cost, {&pose_manifold, nullptr}, at_first);
  ASSERT_TRUE(check.evaluated);
  RowMatrix A_pose(3, kPoseSize), A_foot(3, 3), plus_first(kPoseSize, 6);
  double* first_jacobians[] = {A_pose.data(), A_foot.data()};
  ASSERT_TRUE(cost->Evaluate(at_first, r_first.data(), first_jacobians));
  ASSERT_TRUE(pose_manifold.PlusJacobian(first, plus_first.data()));
  EXPECT_LT(check.max_relative_error, 1e-6) << check.log;
  EXPECT_LT((J_pose_tangent - A_pose * plus_first).cwiseAbs().maxCoeff(),
            1e-9 * (A_pose * plus_first).norm());
  EXPECT_LT((J_foot - A_foot).cwiseAbs().maxCoeff(), 1e-12 * A_foot.norm());
  // And they differ from the Jacobians at the current point (0.15 rad of yaw apart), which
  // is what makes the test above meaningful.
  RowMatrix C_foot(3, 3);
  double* current_jacobians[] = {nullptr, C_foot.data()};
  ASSERT_TRUE(cost->Evaluate(at_current, r_first.data(), current_jacobians));
  EXPECT_GT((C_foot - A_foot).norm(), 0.1 * A_foot.norm());
}

// The start's roll and pitch: r = (R_w_b^T e_z)_xy / sigma, unchanged by any rotation about
// the world vertical.
struct TiltPrior {
  template <typename T>
  bool operator()(const T* pose, T* r) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(pose + 3);
    const Eigen::Matrix<T, 3, 1> up = q.conjugate() * Eigen::Matrix<T, 3, 1>(T(0), T(0), T(1));
    r[0] = up.x() / T(sigma);
    r[1] = up.y() / T(sigma);
    return true;
  }
  double sigma;
};

// A crawl-like window: nodes at 10 Hz joined by IMU preintegration and relative-attitude
// factors, four feet observing footholds that are replaced every 0.6 s (staggered), noisy
// measurements and perturbed initial guesses so that every solve moves the states held by
// the prior. The start priors fix roll and pitch only (and the vertical velocity and the
// biases), so x, y, z and yaw stay unobservable, as for legs and IMU without the known start;
// every factor is exactly invariant under those four motions.
class UnobservableDirections {
 public:
  explicit UnobservableDirections(bool first_estimate_jacobians) {
    SlidingWindowOptions options;
    options.window_nodes = 5;
    options.max_iterations = 10;
    options.max_solver_time_s = 10.0;
    options.first_estimate_jacobians = first_estimate_jacobians;
    smoother_ = std::make_unique<SlidingWindowSmoother>(options);
  }

  // Runs `nodes` nodes; after each marginalisation records the prior's largest relative
  // information along the yaw and the translation directions.
  void Run(int nodes) {
    NodeState start = Truth(0);
    Matrix9d sb_info = Matrix9d::Identity() * 10.0;
    sb_info(0, 0) = sb_info(1, 1) = 0.0;  // horizontal velocity free (it turns with yaw)
    smoother_->Initialize(start, Matrix6d::Zero(), sb_info);
    Remember(0);
    // Roll and pitch from the start: a pose prior's rotation rows would tie yaw to them
    // away from its own linearisation point, a prior on the vertical seen in B does not.
    smoother_->AddFactor(new ceres::AutoDiffCostFunction<TiltPrior, 2, kPoseSize>(new TiltPrior{1e-3}),
                         nullptr, {smoother_->newest_pose_block()});
    for (int k = 0; k < kFeet; ++k) OpenFoothold(k, start.T_w_b);
    for (int n = 1; n <= nodes; ++n) {
      AddNode(n);
      ASSERT_TRUE(smoother_->Solve().usable);
      if (const auto prior = smoother_->marginal_prior()) Measure(*prior);
    }
  }

  double max_yaw = 0.0;          // max over the priors of n^T H n / (|n|^2 lambda_max)
  double max_translation = 0.0;  // the same for x, y, z
  double lambda_max = 0.0;       // of the last prior
  int priors = 0;

 private:
  static constexpr int kFeet = 4;
  static constexpr double kSpeed = 0.1;    // m/s along x
  static constexpr double kYawRate = 0.2;  // rad/s
  static constexpr int kImuPerNode = 10;   // 100 Hz

  NodeState Truth(int n) const {
    const double t = 0.1 * n;
    NodeState s;
    s.t_ns = n * kNodeNs;
    s.T_w_b = Rigid3d(Yaw(kYawRate * t), Eigen::Vector3d(kSpeed * t, 0.0, 0.0));
    s.v_w_b = Eigen::Vector3d(kSpeed, 0.0, 0.0);
    return s;
  }
  Eigen::Vector3d FootInBody(int k) const {
    return Eigen::Vector3d(k < 2 ? 0.1 : -0.1, k % 2 == 0 ? 0.07 : -0.07, -0.14);
  }
  Eigen::Vector3d Noise(double sigma) {
    std::normal_distribution<double> g(0.0, sigma);
    return Eigen::Vector3d(g(rng_), g(rng_), g(rng_));
  }
  void Remember(int /*node*/) {
    kind_[smoother_->newest_pose_block()] = kPose;
    kind_[smoother_->newest_speed_bias_block()] = kSpeedBias;
  }
  void OpenFoothold(int k, const Rigid3d& T_w_b_truth) {
    const Eigen::Vector3d p = T_w_b_truth * FootInBody(k) + Noise(0.005);
    true_foothold_[k] = T_w_b_truth * FootInBody(k);
    foothold_[k] = smoother_->AddLandmark(p.data(), kFootholdSize);
    kind_[smoother_->landmark(foothold_[k])] = kFoothold;
  }

  void AddNode(int n) {
    // IMU samples of the true motion (no acceleration, constant yaw rate) with white noise.
    const NodeState truth = Truth(n);
    ImuNoiseOptions noise;
    auto imu = std::make_shared<ImuPreintegration>(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), noise);
    for (int i = 0; i < kImuPerNode; ++i) {
      const double t = 0.1 * (n - 1) + 0.01 * (i + 0.5);
      const Eigen::Quaterniond q = Yaw(kYawRate * t);
      imu->Integrate(0.01, Eigen::Vector3d(0.0, 0.0, kYawRate) + Noise(0.002),
                     q.conjugate() * Eigen::Vector3d(0.0, 0.0, kGravity) + Noise(0.02));
    }
    NodeState guess = truth;
    guess.T_w_b.t += Noise(0.01);
    guess.T_w_b.q = guess.T_w_b.q * Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Noise(1.0).normalized()));
    smoother_->AddNode(guess, imu);
    Remember(n);
    const Eigen::Quaterniond q_ij = Truth(n - 1).T_w_b.q.conjugate() * truth.T_w_b.q;
    smoother_->AddFactorBetweenNewestPoses(
        MakeRelativeAttitudeFactor(q_ij, Eigen::Matrix3d::Identity() / 1e-3));
    for (int k = 0; k < kFeet; ++k) {
      // Foot k lifts and touches down again every 6 nodes, the feet a node and a half apart.
      if ((n + (3 * k) / 2) % 6 == 0) {
        smoother_->CloseLandmark(foothold_[k]);
        OpenFoothold(k, truth.T_w_b);
      }
      LegKinematicsMeasurement m;
      m.p_b_f = truth.T_w_b.Inverse() * true_foothold_[k] + Noise(kFootSigma);
      m.sqrt_information = Eigen::Matrix3d::Identity() / kFootSigma;
      smoother_->AddFactor(MakeLegKinematicsFactor(m), nullptr, {smoother_->newest_pose_block()},
                           {foothold_[k]});
    }
  }

  void Measure(const MarginalizationPrior& prior) {
    // The four unobservable directions at the prior's linearisation point, in its tangent
    // coordinates: translation dp = e_i for poses and footholds; yaw about the world vertical
    // dp = e_z x p, dphi = R^T e_z (rotation perturbed on the right), dv = e_z x v.
    const int n = prior.tangent_size();
    Eigen::MatrixXd N = Eigen::MatrixXd::Zero(n, 4);
    const Eigen::VectorXd& x = prior.linearization_point();
    const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
    int at = 0;
    for (double* b : prior.blocks()) {
      const int o = prior.TangentOffset(b);
      switch (kind_.at(b)) {
        case kPose: {
          const Eigen::Vector3d p = x.segment<3>(at);
          const Eigen::Quaterniond q(x[at + 6], x[at + 3], x[at + 4], x[at + 5]);
          N.block<3, 3>(o, 0).setIdentity();
          N.block<3, 1>(o, 3) = z.cross(p);
          N.block<3, 1>(o + 3, 3) = q.conjugate() * z;
          at += kPoseSize;
          break;
        }
        case kSpeedBias:
          N.block<3, 1>(o, 3) = z.cross(Eigen::Vector3d(x.segment<3>(at)));
          at += kSpeedBiasSize;
          break;
        case kFoothold:
          N.block<3, 3>(o, 0).setIdentity();
          N.block<3, 1>(o, 3) = z.cross(Eigen::Vector3d(x.segment<3>(at)));
          at += kFootholdSize;
          break;
      }
    }
    const Eigen::MatrixXd& H = prior.information();
    lambda_max = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(H).eigenvalues().maxCoeff();
    for (int c = 0; c < 4; ++c) {
      const Eigen::VectorXd d = N.col(c);
      const double info = d.dot(H * d) / (d.squaredNorm() * lambda_max);
      (c < 3 ? max_translation : max_yaw) = std::max(c < 3 ? max_translation : max_yaw, info);
    }
    ++priors;
  }

  enum Kind { kPose, kSpeedBias, kFoothold };
  std::unique_ptr<SlidingWindowSmoother> smoother_;
  std::mt19937 rng_{7};
  std::map<const double*, Kind> kind_;
  std::array<int64_t, kFeet> foothold_{};
  std::array<Eigen::Vector3d, kFeet> true_foothold_{};
};

TEST(FirstEstimateJacobiansTest, MarginalPriorKeepsYawAndTranslationUnobservable) {
  // 60 nodes through a 5-node window: 55 marginalisations, each folding IMU, attitude and leg
  // factors and the previous prior. With first-estimate Jacobians the prior's information
  // along the four unobservable directions stays at round-off: below 1e-9 of its largest
  // eigenvalue (the eigen-decompositions' round-off is ~1e-16 lambda_max times the
  // condition number, and the eigenvalue floor of the marginalisation is 1e-12 relative).
  // Relinearised instead, the prior's yaw information grows far above that, as information
  // the measurements never gave (the check that this test can fail).
  UnobservableDirections fej(true);
  fej.Run(60);
  ASSERT_GE(fej.priors, 50);
  EXPECT_LT(fej.max_yaw, 1e-9);
  EXPECT_LT(fej.max_translation, 1e-9);

  UnobservableDirections relinearised(false);
  relinearised.Run(60);
  std::cout << "[fej] prior yaw information / lambda_max: first estimates " << fej.max_yaw
            << ", relinearised " << relinearised.max_yaw << "; translation " << fej.max_translation << " / "
            << relinearised.max_translation << "; lambda_max " << fej.lambda_max << std::endl;
  EXPECT_GT(relinearised.max_yaw, 1e-6);
}

}  // namespace
}  // namespace freedog
