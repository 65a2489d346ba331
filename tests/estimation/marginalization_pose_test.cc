// Marginalisation on PoseManifold: a noisy pose chain (optimum kept, prior Jacobian vs
// central differences), chained pose priors, the gauge-free pose graph, and the
// window-sized problem that tests/bench/bench_marginalization.cc times.
#include <algorithm>
#include <iostream>
#include <memory>
#include <random>
#include <vector>

#include <ceres/ceres.h>
#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "estimation/marginalization.h"
#include "estimation/state_blocks.h"
#include "kinematics/rotation.h"
#include "tests/estimation/marginalization_test_problems.h"

namespace freedog {
namespace marginalization_test {
namespace {

// Numerical tangent Jacobian d r(x_k [+] d) / d d of `cost`, central differences.
Eigen::MatrixXd NumericalTangentJacobian(const ceres::CostFunction& cost, const ceres::Manifold& m,
                                         std::vector<double*> blocks, size_t k, double h) {
  const int rows = cost.num_residuals();
  const int t = m.TangentSize();
  Eigen::MatrixXd N(rows, t);
  const Pose x = Eigen::Map<const Pose>(blocks[k]);
  Pose xp, xm;
  Eigen::VectorXd rp(rows), rm(rows);
  for (int i = 0; i < t; ++i) {
    Vector6d d = Vector6d::Zero();
    d[i] = h;
    m.Plus(x.data(), d.data(), xp.data());
    d[i] = -h;
    m.Plus(x.data(), d.data(), xm.data());
    blocks[k] = xp.data();
    cost.Evaluate(blocks.data(), rp.data(), nullptr);
    blocks[k] = xm.data();
    cost.Evaluate(blocks.data(), rm.data(), nullptr);
    N.col(i) = (rp - rm) / (2.0 * h);
  }
  return N;
}
// Analytic tangent Jacobian = ambient Jacobian * PlusJacobian.
std::vector<Eigen::MatrixXd> AnalyticTangentJacobians(const ceres::CostFunction& cost,
                                                      const ceres::Manifold& m,
                                                      const std::vector<double*>& blocks) {
  const int rows = cost.num_residuals();
  std::vector<RowMajorMatrix> amb(blocks.size(), RowMajorMatrix(rows, 7));
  std::vector<double*> jp;
  for (auto& a : amb) jp.push_back(a.data());
  Eigen::VectorXd r(rows);
  EXPECT_TRUE(cost.Evaluate(blocks.data(), r.data(), jp.data()));
  std::vector<Eigen::MatrixXd> out;
  for (size_t k = 0; k < blocks.size(); ++k) {
    Eigen::Matrix<double, 7, 6, Eigen::RowMajor> P;
    m.PlusJacobian(blocks[k], P.data());
    out.push_back(amb[k] * P);
  }
  return out;
}

// ---------------------------------------------------------------------------------------
// Nonlinear pose chain on PoseManifold.

TEST(MarginalizationTest, PoseChainOptimumUnchangedAndJacobianMatchesNumerical) {
  std::mt19937 rng(13);
  PoseManifold manifold;
  const PoseChain chain = MakePoseChain(/*with_prior=*/true, &rng);
  std::vector<Pose> x = Perturbed(chain.truth, 0.1, &rng);

  ceres::Problem full(NotOwning());
  for (const Factor& f : chain.factors) full.AddResidualBlock(f.cost.get(), nullptr, PosePtrs(f.blocks, &x));
  for (auto& p : x) full.SetManifold(p.data(), &manifold);
  const ceres::Solver::Summary s_full = SolveTight(&full);
  ASSERT_TRUE(s_full.IsSolutionUsable());
  ASSERT_GT(s_full.final_cost, 1e-3);  // noisy measurements: a genuinely nonlinear optimum
  const std::vector<Pose> optimum = x;

  Marginalizer marg;
  for (auto& p : x) marg.AddParameterBlock(p.data(), kPoseSize, &manifold);
  for (const Factor& f : chain.factors)
    if (Touches(f, {0})) marg.AddResidualBlock(f.cost.get(), nullptr, PosePtrs(f.blocks, &x));
  const auto prior = marg.Marginalize({x[0].data()});
  ASSERT_EQ(prior->blocks(), (std::vector<double*>{x[1].data(), x[2].data()}));
  EXPECT_EQ(prior->tangent_size(), 12);
  EXPECT_EQ(prior->rank(), 12);  // the prior on pose 0 fixes the gauge
  EXPECT_EQ(prior->TangentOffset(x[2].data()), 6);

  std::unique_ptr<ceres::CostFunction> prior_cost(prior->MakeCostFunction());
  ceres::Problem reduced(NotOwning());
  reduced.AddResidualBlock(prior_cost.get(), nullptr, prior->blocks());
  for (const Factor& f : chain.factors)
    if (!Touches(f, {0})) reduced.AddResidualBlock(f.cost.get(), nullptr, PosePtrs(f.blocks, &x));
  for (int i = 1; i < 5; ++i) reduced.SetManifold(x[static_cast<size_t>(i)].data(), &manifold);
  // Start away from the optimum so that the solver has to find it again.
  const std::vector<Pose> start = Perturbed(optimum, 0.01, &rng);
  for (int i = 1; i < 5; ++i) x[static_cast<size_t>(i)] = start[static_cast<size_t>(i)];
  SolveTight(&reduced);

  // 1e-8: at the full optimum the prior's gradient b* = b_r(marginalised factors) cancels the
  // remaining factors' gradient exactly (b_m = 0 there), so the reduced problem has the same
  // stationary point; the re-solve from 1e-2 away converges to it (both solves polished to
  // |gradient| < 1e-12, see Polish), leaving round-off (measured 4e-14).
  // (The reduced cost is not the full one away from the optimum, but it is
  // tangent to second order there, so the start converges back.)
  double worst = 0.0;
  for (int i = 1; i < 5; ++i) {
    Vector6d d;
    manifold.Minus(x[static_cast<size_t>(i)].data(), optimum[static_cast<size_t>(i)].data(), d.data());
    worst = std::max(worst, d.norm());
  }
  EXPECT_LT(worst, 1e-8);
  std::cout << "pose chain: max |x_reduced [-] x_full| = " << worst << "\n";

  // Jacobian of the prior at the linearisation point vs central differences through
  // PoseManifold::Plus. 1e-6 relative: h = 1e-5 gives O(h^2) truncation and O(1e-16 / h)
  // ~ 1e-11 round-off (measured 7e-12); the analytic Jacobian is exact at x = x_lin.
  for (int i = 1; i < 5; ++i) x[static_cast<size_t>(i)] = optimum[static_cast<size_t>(i)];
  {
    const auto A = AnalyticTangentJacobians(*prior_cost, manifold, prior->blocks());
    for (size_t k = 0; k < 2; ++k) {
      const Eigen::MatrixXd N = NumericalTangentJacobian(*prior_cost, manifold, prior->blocks(), k, 1e-5);
      EXPECT_LT(RelativeError(A[k], N), 1e-6) << "block " << k;
      std::cout << "prior Jacobian at x_lin, block " << k << ": rel. error " << RelativeError(A[k], N)
                << "\n";
    }
  }
  // Away from x_lin: translation-only displacement keeps the Jacobian exact (the Minus is a
  // plain difference there), a rotation of 1e-3 rad makes it first-order, error up to about
  // |dphi|/2 (the omitted Jr^-1(dphi)) = 8.7e-4 for |dphi| = 1.7e-3 (measured 5.5e-4);
  // bound 1e-3.
  {
    Vector6d d;
    d << 0.3, -0.2, 0.1, 0.0, 0.0, 0.0;
    manifold.Plus(optimum[1].data(), d.data(), x[1].data());
    const auto A = AnalyticTangentJacobians(*prior_cost, manifold, prior->blocks());
    const Eigen::MatrixXd N = NumericalTangentJacobian(*prior_cost, manifold, prior->blocks(), 0, 1e-5);
    EXPECT_LT(RelativeError(A[0], N), 1e-6);
    d << 0.0, 0.0, 0.0, 1e-3, -1e-3, 1e-3;
    manifold.Plus(optimum[1].data(), d.data(), x[1].data());
    const auto A2 = AnalyticTangentJacobians(*prior_cost, manifold, prior->blocks());
    const Eigen::MatrixXd N2 = NumericalTangentJacobian(*prior_cost, manifold, prior->blocks(), 0, 1e-5);
    EXPECT_LT(RelativeError(A2[0], N2), 1e-3);
    std::cout << "prior Jacobian 1.7e-3 rad from x_lin: rel. error " << RelativeError(A2[0], N2) << "\n";
  }
}

// Chaining through the PoseManifold: pose 0 then pose 1 (with the first prior as a residual)
// equals both at once when linearised at the same point.
TEST(MarginalizationTest, ChainedPosePriorEqualsJointMarginalization) {
  std::mt19937 rng(14);
  PoseManifold manifold;
  const PoseChain chain = MakePoseChain(/*with_prior=*/true, &rng);
  std::vector<Pose> x = Perturbed(chain.truth, 0.05, &rng);

  Marginalizer first;
  for (auto& p : x) first.AddParameterBlock(p.data(), kPoseSize, &manifold);
  for (const Factor& f : chain.factors)
    if (Touches(f, {0})) first.AddResidualBlock(f.cost.get(), nullptr, PosePtrs(f.blocks, &x));
  const auto p1 = first.Marginalize({x[0].data()});
  std::unique_ptr<ceres::CostFunction> p1_cost(p1->MakeCostFunction());

  Marginalizer second;
  for (auto& p : x) second.AddParameterBlock(p.data(), kPoseSize, &manifold);
  second.AddResidualBlock(p1_cost.get(), nullptr, p1->blocks());
  for (const Factor& f : chain.factors)
    if (Touches(f, {1}) && !Touches(f, {0}))
      second.AddResidualBlock(f.cost.get(), nullptr, PosePtrs(f.blocks, &x));
  const auto chained = second.Marginalize({x[1].data()});

  Marginalizer joint;
  for (auto& p : x) joint.AddParameterBlock(p.data(), kPoseSize, &manifold);
  for (const Factor& f : chain.factors)
    if (Touches(f, {0, 1})) joint.AddResidualBlock(f.cost.get(), nullptr, PosePtrs(f.blocks, &x));
  const auto both = joint.Marginalize({x[0].data(), x[1].data()});

  ASSERT_EQ(chained->blocks(), both->blocks());
  EXPECT_EQ(both->tangent_size(), 12);  // poses 2 (via 0-2, 1-2) and 3 (via 1-3)
  // 1e-9 relative: at x_lin the prior's tangent Jacobian is exactly J (MinusJacobian *
  // PlusJacobian = I up to rounding), so the algebra is the same up to round-off.
  EXPECT_LT(RelativeError(chained->information(), both->information()), 1e-9);
  EXPECT_LT(RelativeError(chained->gradient(), both->gradient()), 1e-9);
}

// ---------------------------------------------------------------------------------------
// Rank deficiency: the gauge-free pose graph.

TEST(MarginalizationTest, GaugeFreePoseGraphGivesFinitePriorOfRankSix) {
  std::mt19937 rng(15);
  PoseManifold manifold;
  const PoseChain chain = MakePoseChain(/*with_prior=*/false, &rng);
  std::vector<Pose> x = Perturbed(chain.truth, 0.05, &rng);

  Marginalizer marg;
  for (auto& p : x) marg.AddParameterBlock(p.data(), kPoseSize, &manifold);
  for (const Factor& f : chain.factors)
    if (Touches(f, {0})) marg.AddResidualBlock(f.cost.get(), nullptr, PosePtrs(f.blocks, &x));
  const auto prior = marg.Marginalize({x[0].data()});
  ASSERT_EQ(prior->tangent_size(), 12);
  // Relative factors 0-1, 0-2 constrain only the relative pose of 1 and 2 once pose 0 is
  // eliminated: 6 of 12 directions; the 6-dof global gauge stays unobservable.
  EXPECT_EQ(prior->rank(), 6);
  EXPECT_TRUE(prior->information().allFinite());
  EXPECT_TRUE(prior->gradient().allFinite());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(prior->information());
  const double lmax = es.eigenvalues().maxCoeff();
  int significant = 0;
  for (int i = 0; i < 12; ++i) significant += es.eigenvalues()[i] > 1e-9 * lmax ? 1 : 0;
  EXPECT_EQ(significant, 6);

  // The gauge T -> G T (G applied to both poses) lies in the null space: |H v| / (lmax |v|)
  // < 1e-8 (central differences of the orbit with eps = 1e-6: O(eps^2) truncation and
  // O(1e-16 / eps) ~ 1e-10 round-off; measured at most 4e-11).
  PoseManifold m;
  for (int g = 0; g < 6; ++g) {
    Eigen::VectorXd v(12);
    for (int k = 0; k < 2; ++k) {
      const Pose& T = x[static_cast<size_t>(k + 1)];
      Vector6d dp, dm;
      for (double sgn : {1.0, -1.0}) {
        Vector6d xi = Vector6d::Zero();
        xi[g] = sgn * 1e-6;
        const Eigen::Quaterniond G = QuaternionExp<double>(Eigen::Vector3d(xi.tail<3>()));
        const Pose GT = MakePose(G * T.head<3>() + xi.head<3>(), G * Q(T));
        m.Minus(GT.data(), T.data(), sgn > 0 ? dp.data() : dm.data());
      }
      v.segment<6>(6 * k) = (dp - dm) / 2e-6;
    }
    EXPECT_LT((prior->information() * v).norm() / (lmax * v.norm()), 1e-8) << "gauge " << g;
  }

  // The cost function is finite and has `rank` residuals.
  std::unique_ptr<ceres::CostFunction> cost(prior->MakeCostFunction());
  EXPECT_EQ(cost->num_residuals(), 6);
  Eigen::VectorXd r(6);
  ASSERT_TRUE(cost->Evaluate(prior->blocks().data(), r.data(), nullptr));
  EXPECT_TRUE(r.allFinite());
}

// ---------------------------------------------------------------------------------------
// The window-sized problem (marginalization_test_problems.h); its cost is measured by
// tests/bench/bench_marginalization.cc.

TEST(MarginalizationTest, FortyTwoDimensionalWindowPriorIsFiniteAndFullRank) {
  WindowProblem w;
  const auto prior = w.marg.Marginalize(w.gone);
  ASSERT_EQ(prior->tangent_size() + WindowProblem::kEliminatedSize, WindowProblem::kTangentSize);
  EXPECT_TRUE(prior->information().allFinite());
  EXPECT_TRUE(prior->gradient().allFinite());
  // Full rank 27: the absolute prior on pose 0 fixes the gauge, so poses 1, 2 are fully
  // constrained through the relative factors, and the dense old prior (24 rows over sb0,
  // sb1 and both footholds) constrains every Euclidean direction.
  EXPECT_EQ(prior->rank(), 27);
}

}  // namespace
}  // namespace marginalization_test
}  // namespace freedog
