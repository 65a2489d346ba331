#include "estimation/sliding_window_smoother.h"

#include <random>

#include <ceres/autodiff_cost_function.h>
#include <gtest/gtest.h>

namespace freedog {
namespace {

// z = p_w_b + c: a measurement through an unknown constant offset c, standing in for a
// calibration block (T_b_c, td) that every node's observations share.
struct OffsetResidual {
  template <typename T>
  bool operator()(const T* pose, const T* c, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = (pose[i] + c[i] - T(z[i])) / T(sigma);
    return true;
  }
  Eigen::Vector3d z;
  double sigma;
};

Matrix6d Diagonal6(double sigma) { return Matrix6d::Identity() / sigma; }
Matrix9d Diagonal9(double sigma) { return Matrix9d::Identity() / sigma; }

TEST(SlidingWindowSmootherTest, StaticBlockIsEstimatedThroughMarginalisation) {
  // Poses pinned by 1 mm priors, 40 offset measurements with 1 cm noise: the least-squares
  // offset is the mean of z - p (to the priors' 1e-3 / sqrt(40) influence). The window keeps
  // 5 nodes, so 35 of the measurements reach c only through the marginal prior; the window
  // and the batch solution must both equal the mean to 2e-4 m.
  for (bool batch : {false, true}) {
    SlidingWindowOptions options;
    options.window_nodes = 5;
    options.keep_history = batch;
    options.max_iterations = 20;
    options.max_solver_time_s = 1.0;
    SlidingWindowSmoother smoother(options);
    NodeState start;
    start.t_ns = 0;
    smoother.Initialize(start, Diagonal6(1e-3), Diagonal9(1.0));
    double c[3] = {0.0, 0.0, 0.0};
    smoother.AddStaticBlock(c, 3);
    const Eigen::Vector3d c_true(0.1, -0.2, 0.05);
    std::mt19937 rng(11);
    std::normal_distribution<double> noise(0.0, 0.01);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int k = 1; k <= 40; ++k) {
      NodeState guess;
      guess.t_ns = k * 100000000LL;
      guess.T_w_b = Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.05 * k, 0.0, 0.0));
      smoother.AddNode(guess, nullptr);
      smoother.AddFactor(MakePosePriorFactor(guess.T_w_b, Diagonal6(1e-3)), nullptr,
                         {smoother.newest_pose_block()});
      const Eigen::Vector3d z = guess.T_w_b.t + c_true + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
      sum += z - guess.T_w_b.t;
      smoother.AddFactor(new ceres::AutoDiffCostFunction<OffsetResidual, 3, kPoseSize, 3>(new OffsetResidual{z, 0.01}),
                         nullptr, {smoother.newest_pose_block(), c});
      const WindowSolveSummary summary = smoother.Solve();
      ASSERT_TRUE(summary.usable) << summary.message;
      EXPECT_LE(smoother.num_window_nodes(), 5u);
    }
    if (batch) {
      ASSERT_TRUE(smoother.SolveBatch().usable);
    }
    const Eigen::Vector3d mean = sum / 40.0;
    EXPECT_LT((Eigen::Map<Eigen::Vector3d>(c) - mean).norm(), 2e-4) << (batch ? "batch" : "window");
  }
}

}  // namespace
}  // namespace freedog
