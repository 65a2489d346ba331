#include "estimation/sliding_window_smoother.h"

#include <optional>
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

// z = p_l - p_w_b: a landmark seen from a node's position (a foothold seen through the leg
// kinematics, without the rotation).
struct LandmarkResidual {
  template <typename T>
  bool operator()(const T* pose, const T* l, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = (l[i] - pose[i] - T(z[i])) / T(sigma);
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
      smoother.AddFactor(
          new ceres::AutoDiffCostFunction<OffsetResidual, 3, kPoseSize, 3>(new OffsetResidual{z, 0.01}),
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

TEST(SlidingWindowSmootherTest, LandmarkStaysUntilItsLastObserverIsMarginalised) {
  // Nodes pinned by 1 mm priors at x = 0.05 k; a landmark at p_true seen without noise from
  // nodes 1-4 (1 cm sigma), then closed. The window keeps 3 nodes, so the landmark must stay
  // while node 4 is in the window and go with it; its estimate after the solves equals
  // p_true to 1e-6 m (noise-free observations, the priors at the true poses).
  SlidingWindowOptions options;
  options.window_nodes = 3;
  options.max_iterations = 20;
  options.max_solver_time_s = 1.0;
  SlidingWindowSmoother smoother(options);
  NodeState start;
  smoother.Initialize(start, Diagonal6(1e-3), Diagonal9(1.0));
  const Eigen::Vector3d p_true(1.0, 2.0, 0.5);
  const Eigen::Vector3d p_initial = Eigen::Vector3d::Zero();
  const int64_t id = smoother.AddLandmark(p_initial.data(), 3);
  EXPECT_EQ(id, 0);
  EXPECT_TRUE(smoother.IsLandmarkOpen(id));
  auto add_node = [&](int k) {
    NodeState guess;
    guess.t_ns = k * 100000000LL;
    guess.T_w_b = Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.05 * k, 0.0, 0.0));
    smoother.AddNode(guess, nullptr);
    smoother.AddFactor(MakePosePriorFactor(guess.T_w_b, Diagonal6(1e-3)), nullptr,
                       {smoother.newest_pose_block()});
    return guess.T_w_b.t;
  };
  int64_t last_observation = -1;
  for (int k = 1; k <= 4; ++k) {
    const Eigen::Vector3d p_w_b = add_node(k);
    last_observation = smoother.AddFactor(new ceres::AutoDiffCostFunction<LandmarkResidual, 3, kPoseSize, 3>(
                                              new LandmarkResidual{p_true - p_w_b, 0.01}),
                                          nullptr, {smoother.newest_pose_block()}, {id});
    if (k == 1) {
      // Before any solve the whitened residual is at the initial guess: |p_initial - p_true| / sigma.
      const std::optional<double> norm = smoother.ResidualNorm(last_observation);
      ASSERT_TRUE(norm.has_value());
      EXPECT_NEAR(*norm, (p_initial - p_true).norm() / 0.01, 1e-9);
    }
    ASSERT_TRUE(smoother.Solve().usable);
  }
  smoother.CloseLandmark(id);
  EXPECT_FALSE(smoother.IsLandmarkOpen(id));
  EXPECT_EQ(smoother.num_open_landmarks(), 0u);
  ASSERT_NE(smoother.landmark(id), nullptr);
  EXPECT_LT((Eigen::Map<const Eigen::Vector3d>(smoother.landmark(id)) - p_true).norm(), 1e-6);
  const std::optional<double> norm = smoother.ResidualNorm(last_observation);
  ASSERT_TRUE(norm.has_value());
  EXPECT_LT(*norm, 1e-3);
  // A closed landmark takes no more observations.
  EXPECT_THROW(smoother.AddFactor(new ceres::AutoDiffCostFunction<LandmarkResidual, 3, kPoseSize, 3>(
                                      new LandmarkResidual{Eigen::Vector3d::Zero(), 0.01}),
                                  nullptr, {smoother.newest_pose_block()}, {id}),
               std::invalid_argument);
  // Nodes 5 and 6: node 4 (the last observer) is still in the window [4, 5, 6].
  for (int k = 5; k <= 6; ++k) {
    add_node(k);
    ASSERT_TRUE(smoother.Solve().usable);
  }
  EXPECT_EQ(smoother.num_landmarks(), 1u);
  // Node 7 pushes node 4 out, and the landmark with it (into the prior).
  add_node(7);
  ASSERT_TRUE(smoother.Solve().usable);
  EXPECT_EQ(smoother.num_window_nodes(), 3u);
  EXPECT_EQ(smoother.num_landmarks(), 0u);
  EXPECT_EQ(smoother.landmark(id), nullptr);
  EXPECT_FALSE(smoother.ResidualNorm(last_observation).has_value());
}

// Nodes at 0.1 s along x, each observing the static offset c once (OffsetResidual, sigma
// 1 cm); with pose priors of `pose_sigma` on every node when pose_sigma > 0.
struct OffsetWindow {
  explicit OffsetWindow(double pose_sigma, int nodes = 12) : smoother(Options()) {
    NodeState start;
    smoother.Initialize(start, Diagonal6(1e-3), Diagonal9(1.0));
    smoother.AddStaticBlock(c, 3);
    for (int k = 1; k <= nodes; ++k) {
      NodeState guess;
      guess.t_ns = k * 100000000LL;
      guess.T_w_b = Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.05 * k, 0.0, 0.0));
      smoother.AddNode(guess, nullptr);
      if (pose_sigma > 0.0) {
        smoother.AddFactor(MakePosePriorFactor(guess.T_w_b, Diagonal6(pose_sigma)), nullptr,
                           {smoother.newest_pose_block()});
      }
      const Eigen::Vector3d z = guess.T_w_b.t + Eigen::Vector3d(0.1, -0.2, 0.05);
      smoother.AddFactor(
          new ceres::AutoDiffCostFunction<OffsetResidual, 3, kPoseSize, 3>(new OffsetResidual{z, 0.01}),
          nullptr, {smoother.newest_pose_block(), c});
      smoother.Solve();
    }
  }
  static SlidingWindowOptions Options() {
    SlidingWindowOptions o;
    o.window_nodes = 5;
    o.max_iterations = 10;
    o.max_solver_time_s = 1.0;
    return o;
  }
  SlidingWindowSmoother smoother;
  double c[3] = {0.0, 0.0, 0.0};
};

TEST(SlidingWindowSmootherTest, RecentStaticInformationIsTheSchurComplementOfTheWindow) {
  // Every window node pinned by a 1 mm prior and observing c with 1 cm: eliminating the
  // node gives each observation an information 1 / (0.01^2 + 0.001^2) per axis; the window
  // holds 5 nodes. The prior's information (marginalised nodes) is left out.
  OffsetWindow w(1e-3);
  const std::optional<Eigen::MatrixXd> info = w.smoother.RecentStaticInformation({w.c});
  ASSERT_TRUE(info.has_value());
  ASSERT_EQ(info->rows(), 3);
  const double expected = 5.0 / (1e-4 + 1e-6);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR((*info)(i, i), expected, 1e-6 * expected);
  EXPECT_LT(info->cwiseAbs().maxCoeff() - info->diagonal().maxCoeff(), 1e-6 * expected);
}

TEST(SlidingWindowSmootherTest, RecentStaticInformationIsZeroWhenTheWindowCannotSeparateTheBlock) {
  // No pose priors: a node's position and c enter only as their sum, so the window's own
  // factors say nothing about c (only the prior, left out, pins it). The information must
  // vanish to round-off against the 1e4 a single observation would carry.
  OffsetWindow w(0.0);
  const std::optional<Eigen::MatrixXd> info = w.smoother.RecentStaticInformation({w.c});
  ASSERT_TRUE(info.has_value());
  EXPECT_LT(info->cwiseAbs().maxCoeff(), 1e-3);
}

TEST(SlidingWindowSmootherTest, HeldStaticBlockKeepsItsValueAndItsCovarianceIsReported) {
  OffsetWindow w(1e-3, 6);
  const Eigen::Vector3d before = Eigen::Map<Eigen::Vector3d>(w.c);
  EXPECT_NEAR(before.x(), 0.1, 1e-3);
  // The covariance of c from all 6 observations (window and prior): sigma^2 / 6 per axis,
  // to the node priors' share.
  const std::optional<Eigen::MatrixXd> C = w.smoother.StaticBlockCovariance({w.c});
  ASSERT_TRUE(C.has_value());
  EXPECT_NEAR((*C)(0, 0), (1e-4 + 1e-6) / 6.0, 0.05 * 1e-4 / 6.0);
  w.smoother.SetStaticBlockConstant(w.c, true);
  EXPECT_TRUE(w.smoother.IsStaticBlockConstant(w.c));
  EXPECT_FALSE(w.smoother.StaticBlockCovariance({w.c}).has_value());  // held: no covariance
  w.c[0] = 0.3;  // moved by hand: the solves must leave it there
  NodeState guess;
  guess.t_ns = 700000000LL;
  w.smoother.AddNode(guess, nullptr);
  w.smoother.AddFactor(MakePosePriorFactor(guess.T_w_b, Diagonal6(1e-3)), nullptr,
                       {w.smoother.newest_pose_block()});
  ASSERT_TRUE(w.smoother.Solve().usable);
  EXPECT_EQ(w.c[0], 0.3);
  EXPECT_THROW(w.smoother.SetStaticBlockConstant(nullptr, true), std::invalid_argument);
}

TEST(SlidingWindowSmootherTest, BracketFindsTheNodesAroundATime) {
  OffsetWindow w(1e-3);  // 12 nodes, window of 5: nodes at 0.8 ... 1.2 s
  EXPECT_EQ(w.smoother.oldest_t_ns(), 800000000LL);
  EXPECT_FALSE(w.smoother.Bracket(799999999LL).has_value());
  EXPECT_FALSE(w.smoother.Bracket(1200000001LL).has_value());
  const auto b = w.smoother.Bracket(950000000LL);
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(b->t_a_ns, 900000000LL);
  EXPECT_EQ(b->t_b_ns, 1000000000LL);
  EXPECT_NEAR(PoseFromBlock(b->pose_a).t.x(), 0.45, 1e-3);
  // The newest node's own stamp takes the last interval; an interior node starts its own.
  EXPECT_EQ(w.smoother.Bracket(1200000000LL)->t_a_ns, 1100000000LL);
  EXPECT_EQ(w.smoother.Bracket(1000000000LL)->t_a_ns, 1000000000LL);
}

}  // namespace
}  // namespace freedog
