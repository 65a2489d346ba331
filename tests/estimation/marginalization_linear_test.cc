// Marginalisation of linear Gaussian problems over Euclidean blocks: agreement with the
// full solve, chained priors, singular and rank-zero cases, and the errors Marginalize
// throws.
#include <iostream>
#include <memory>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "estimation/marginalization.h"
#include "estimation/state_blocks.h"
#include "tests/estimation/marginalization_test_problems.h"

namespace freedog {
namespace marginalization_test {
namespace {

// Dense covariance of `blocks` (Euclidean) from ceres::Covariance.
Eigen::MatrixXd CeresCovariance(ceres::Problem* problem, const std::vector<const double*>& blocks) {
  ceres::Covariance::Options o;
  o.algorithm_type = ceres::DENSE_SVD;
  ceres::Covariance cov(o);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (size_t i = 0; i < blocks.size(); ++i)
    for (size_t j = i; j < blocks.size(); ++j) pairs.emplace_back(blocks[i], blocks[j]);
  EXPECT_TRUE(cov.Compute(pairs, problem));
  int n = 0;
  for (const double* b : blocks) n += problem->ParameterBlockSize(b);
  RowMajorMatrix C(n, n);
  EXPECT_TRUE(cov.GetCovarianceMatrix(blocks, C.data()));
  return C;
}

// ---------------------------------------------------------------------------------------
// Linear Gaussian chain: marginalising x0, x1 then solving = solving the full problem.

TEST(MarginalizationTest, LinearChainMatchesFullSolveAndCovariance) {
  std::mt19937 rng(11);
  const std::vector<Factor> factors = MakeLinearChain(&rng);
  std::vector<Eigen::VectorXd> init;
  for (int i = 0; i < 5; ++i) init.push_back(RandomVector(3, 3.0, &rng));

  // Full problem.
  std::vector<Eigen::VectorXd> full = init;
  ceres::Problem full_problem(NotOwning());
  for (const Factor& f : factors) full_problem.AddResidualBlock(f.cost.get(), nullptr, Ptrs(f.blocks, &full));
  SolveTight(&full_problem);

  // Marginalise x0, x1 at the (non-optimal) initial values: for a linear problem the prior
  // is exact wherever it is linearised.
  std::vector<Eigen::VectorXd> red = init;
  Marginalizer marg;
  for (auto& x : red) marg.AddParameterBlock(x.data(), 3);
  const std::vector<int> gone = {0, 1};
  for (const Factor& f : factors)
    if (Touches(f, gone)) marg.AddResidualBlock(f.cost.get(), nullptr, Ptrs(f.blocks, &red));
  const auto prior = marg.Marginalize({red[0].data(), red[1].data()});
  ASSERT_EQ(prior->blocks().size(), 1u);  // only x2 is linked to x0, x1
  EXPECT_EQ(prior->blocks()[0], red[2].data());
  EXPECT_EQ(prior->tangent_size(), 3);
  EXPECT_EQ(prior->rank(), 3);
  EXPECT_EQ(prior->TangentOffset(red[2].data()), 0);
  EXPECT_EQ(prior->TangentOffset(red[0].data()), -1);

  std::unique_ptr<ceres::CostFunction> prior_cost(prior->MakeCostFunction());
  ceres::Problem red_problem(NotOwning());
  red_problem.AddResidualBlock(prior_cost.get(), nullptr, prior->blocks());
  for (const Factor& f : factors)
    if (!Touches(f, gone)) red_problem.AddResidualBlock(f.cost.get(), nullptr, Ptrs(f.blocks, &red));
  SolveTight(&red_problem);

  // 1e-9: both are exact linear least-squares solutions; they differ only by round-off
  // (J^T J of the full problem has condition number ~1e2) and the solver's termination, far
  // below 1e-9.
  for (int i = 2; i < 5; ++i) {
    EXPECT_LT((red[static_cast<size_t>(i)] - full[static_cast<size_t>(i)]).norm(), 1e-9) << "x" << i;
  }

  // Marginal covariance of x2..x4: Schur complement of the full information = inverse of
  // the corresponding block of the full covariance. 1e-9 relative: round-off only.
  const Eigen::MatrixXd C_full =
      CeresCovariance(&full_problem, {full[2].data(), full[3].data(), full[4].data()});
  const Eigen::MatrixXd C_red = CeresCovariance(&red_problem, {red[2].data(), red[3].data(), red[4].data()});
  EXPECT_LT(RelativeError(C_red, C_full), 1e-9);
  std::cout << "linear chain: |dx|max ~ " << (red[4] - full[4]).norm() << ", covariance rel. error "
            << RelativeError(C_red, C_full) << "\n";
}

// ---------------------------------------------------------------------------------------
// Chained priors: marginalising x0, then x1 with the first prior as a residual, equals
// marginalising both at once.

TEST(MarginalizationTest, ChainedPriorEqualsJointMarginalization) {
  std::mt19937 rng(12);
  const std::vector<Factor> factors = MakeLinearChain(&rng);
  std::vector<Eigen::VectorXd> x;
  for (int i = 0; i < 5; ++i) x.push_back(RandomVector(3, 3.0, &rng));

  Marginalizer first;
  for (auto& v : x) first.AddParameterBlock(v.data(), 3);
  for (const Factor& f : factors)
    if (Touches(f, {0})) first.AddResidualBlock(f.cost.get(), nullptr, Ptrs(f.blocks, &x));
  const auto p1 = first.Marginalize({x[0].data()});
  ASSERT_EQ(p1->blocks().size(), 1u);
  EXPECT_EQ(p1->blocks()[0], x[1].data());

  // The window moves: the estimate of x1, x2 changes before the next marginalisation. The
  // prior is linear in x1 and the problem is linear, so the result must not depend on it.
  x[1] += RandomVector(3, 0.5, &rng);
  x[2] += RandomVector(3, 0.5, &rng);

  std::unique_ptr<ceres::CostFunction> p1_cost(p1->MakeCostFunction());
  Marginalizer second;
  for (auto& v : x) second.AddParameterBlock(v.data(), 3);
  second.AddResidualBlock(p1_cost.get(), nullptr, p1->blocks());
  for (const Factor& f : factors)
    if (Touches(f, {1}) && !Touches(f, {0}))
      second.AddResidualBlock(f.cost.get(), nullptr, Ptrs(f.blocks, &x));
  const auto chained = second.Marginalize({x[1].data()});

  Marginalizer joint;
  for (auto& v : x) joint.AddParameterBlock(v.data(), 3);
  for (const Factor& f : factors)
    if (Touches(f, {0, 1})) joint.AddResidualBlock(f.cost.get(), nullptr, Ptrs(f.blocks, &x));
  const auto both = joint.Marginalize({x[0].data(), x[1].data()});

  ASSERT_EQ(chained->blocks(), both->blocks());
  // 1e-10 relative: identical algebra up to the order of floating-point operations.
  EXPECT_LT(RelativeError(chained->information(), both->information()), 1e-10);
  EXPECT_LT(RelativeError(chained->gradient(), both->gradient()), 1e-10);
  std::cout << "chained vs joint: information rel. error "
            << RelativeError(chained->information(), both->information()) << ", gradient "
            << RelativeError(chained->gradient(), both->gradient()) << "\n";
}

TEST(MarginalizationTest, PriorAboutAnotherLinearisationPointPredictsTheSameResiduals) {
  // SetLinearizationPoint (first-estimate Jacobians) re-expresses the prior about a given
  // point: same information, linearization_point() that point, and, the problem being
  // linear, the same residual at every x (1e-10 relative: the same algebra in another order).
  std::mt19937 rng(21);
  const std::vector<Factor> factors = MakeLinearChain(&rng);
  std::vector<Eigen::VectorXd> x;
  for (int i = 0; i < 5; ++i) x.push_back(RandomVector(3, 3.0, &rng));
  const Eigen::VectorXd first_x1 = x[1] + RandomVector(3, 0.5, &rng);

  auto marginalize = [&](bool shifted) {
    Marginalizer m;
    for (auto& v : x) m.AddParameterBlock(v.data(), 3);
    for (const Factor& f : factors)
      if (Touches(f, {0})) m.AddResidualBlock(f.cost.get(), nullptr, Ptrs(f.blocks, &x));
    if (shifted) m.SetLinearizationPoint(x[1].data(), first_x1.data());
    return m.Marginalize({x[0].data()});
  };
  const auto plain = marginalize(false);
  const auto shifted = marginalize(true);
  EXPECT_EQ(shifted->linearization_point(), first_x1);
  EXPECT_LT(RelativeError(shifted->information(), plain->information()), 1e-12);

  std::unique_ptr<ceres::CostFunction> a(plain->MakeCostFunction()), b(shifted->MakeCostFunction());
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd at = x[1] + RandomVector(3, 1.0, &rng);
    const double* p[] = {at.data()};
    Eigen::VectorXd ra(a->num_residuals()), rb(b->num_residuals());
    ASSERT_TRUE(a->Evaluate(p, ra.data(), nullptr));
    ASSERT_TRUE(b->Evaluate(p, rb.data(), nullptr));
    EXPECT_LT(RelativeError(rb, ra), 1e-10);
  }
  // The gradient at the shifted point is b* - H* (x1 - first_x1).
  EXPECT_LT(RelativeError(shifted->gradient(),
                          Eigen::VectorXd(plain->gradient() - plain->information() * (x[1] - first_x1))),
            1e-10);
}

// ---------------------------------------------------------------------------------------
// Rank deficiency.

TEST(MarginalizationTest, SingularMarginalizedBlockIsPseudoInverted) {
  // x0 is constrained in one direction only (a 1-D relative residual x1[0] - x0[0]), so
  // H_mm has rank 1 and a plain inverse would be infinite. Eliminating x0 removes that
  // residual's information entirely (x0[0] absorbs it), leaving exactly the absolute
  // factor on x1: H* = W^T W, b* = W^T r.
  std::mt19937 rng(16);
  std::vector<Eigen::VectorXd> x = {RandomVector(3, 1.0, &rng), RandomVector(3, 1.0, &rng)};
  Eigen::MatrixXd e0 = Eigen::MatrixXd::Zero(1, 3);
  e0(0, 0) = 4.0;
  LinearResidual rel({-e0, e0}, Eigen::VectorXd::Constant(1, 0.5));
  const Eigen::MatrixXd W = RandomSqrtInfo(3, 3.0, &rng);
  const Eigen::VectorXd z = RandomVector(3, 1.0, &rng);
  const auto abs = Absolute(W, z);

  Marginalizer marg;
  for (auto& v : x) marg.AddParameterBlock(v.data(), 3);
  marg.AddResidualBlock(&rel, nullptr, {x[0].data(), x[1].data()});
  marg.AddResidualBlock(abs.get(), nullptr, {x[1].data()});
  const auto prior = marg.Marginalize({x[0].data()});
  EXPECT_TRUE(prior->information().allFinite());
  EXPECT_EQ(prior->rank(), 3);
  // 1e-10 relative: the Schur term cancels the rel. factor up to eigen-solver round-off.
  EXPECT_LT(RelativeError(prior->information(), W.transpose() * W), 1e-10);
  EXPECT_LT(RelativeError(prior->gradient(), W.transpose() * (W * (x[1] - z))), 1e-10);
}

TEST(MarginalizationTest, PureRelativeFactorLeavesRankZeroPrior) {
  // Eliminating x0 from a single odometry factor leaves no information on x1 at all.
  std::mt19937 rng(17);
  std::vector<Eigen::VectorXd> x = {RandomVector(3, 1.0, &rng), RandomVector(3, 1.0, &rng)};
  const auto odo = Between(RandomSqrtInfo(3, 5.0, &rng), RandomVector(3, 1.0, &rng));
  Marginalizer marg;
  for (auto& v : x) marg.AddParameterBlock(v.data(), 3);
  marg.AddResidualBlock(odo.get(), nullptr, {x[0].data(), x[1].data()});
  const auto prior = marg.Marginalize({x[0].data()});
  EXPECT_EQ(prior->rank(), 0);
  EXPECT_EQ(prior->information().norm(), 0.0);  // J is the zero row by construction
  std::unique_ptr<ceres::CostFunction> cost(prior->MakeCostFunction());
  EXPECT_EQ(cost->num_residuals(), 1);
  double r = 1.0;
  ASSERT_TRUE(cost->Evaluate(prior->blocks().data(), &r, nullptr));
  EXPECT_EQ(r, 0.0);
}

// ---------------------------------------------------------------------------------------
// Errors.

TEST(MarginalizationTest, UndeclaredBlockAndFailedEvaluationThrow) {
  std::vector<Eigen::VectorXd> x = {Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3)};
  const auto odo = Between(Eigen::MatrixXd::Identity(3, 3), Eigen::VectorXd::Ones(3));
  {
    Marginalizer marg;
    marg.AddParameterBlock(x[0].data(), 3);
    marg.AddResidualBlock(odo.get(), nullptr, {x[0].data(), x[1].data()});
    EXPECT_THROW(marg.Marginalize({x[0].data()}), std::invalid_argument);
  }
  {
    Marginalizer marg;
    marg.AddParameterBlock(x[0].data(), 3);
    EXPECT_THROW(marg.Marginalize({x[1].data()}), std::invalid_argument);
  }
  {
    struct Failing : ceres::SizedCostFunction<1, 3> {
      bool Evaluate(double const* const*, double*, double**) const override { return false; }
    } failing;
    Marginalizer marg;
    marg.AddParameterBlock(x[0].data(), 3);
    marg.AddResidualBlock(&failing, nullptr, {x[0].data()});
    EXPECT_THROW(marg.Marginalize({x[0].data()}), std::invalid_argument);
  }
  {
    PoseManifold m;
    Marginalizer marg;
    EXPECT_THROW(marg.AddParameterBlock(x[0].data(), 3, &m), std::invalid_argument);
  }
}

TEST(InformationOnRowsTest, IsTheSchurComplementOfTheOtherRows) {
  // A well-conditioned 4x4 information with rows of very different scales (metres against
  // seconds): the helper must equal the textbook Schur complement onto rows 1..2 to 1e-9
  // relative (the 1e-10 damping), and refuse rows outside the matrix.
  Eigen::Matrix4d A;
  A << 2, 0.3, 0, 0.1, 0.5, 3, 0.2, 0, 0, 0.4, 1, 0.3, 0.2, 0, 0.1, 2;
  const Eigen::Vector4d scale(1e3, 1.0, 1e-2, 10.0);
  const Eigen::Matrix4d H = scale.asDiagonal() * (A.transpose() * A) * scale.asDiagonal();
  const Eigen::MatrixXd S = InformationOnRows(H, 1, 2);
  const Eigen::Matrix2d Hbb = H.block<2, 2>(1, 1);
  Eigen::Matrix2d Hbo, Hoo;
  Hbo << H(1, 0), H(1, 3), H(2, 0), H(2, 3);
  Hoo << H(0, 0), H(0, 3), H(3, 0), H(3, 3);
  const Eigen::Matrix2d expected = Hbb - Hbo * Hoo.inverse() * Hbo.transpose();
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j)
      EXPECT_NEAR(S(i, j), expected(i, j), 1e-9 * std::sqrt(expected(i, i) * expected(j, j))) << i << j;
  }
  EXPECT_THROW(InformationOnRows(H, 3, 2), std::invalid_argument);
}

}  // namespace
}  // namespace marginalization_test
}  // namespace freedog
