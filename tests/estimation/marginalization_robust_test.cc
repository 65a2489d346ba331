// Marginalisation through robust losses: Huber inside and far outside its quadratic region,
// and the Triggs correction where rho'' > 0.
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <ceres/ceres.h>
#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "estimation/marginalization.h"
#include "tests/estimation/marginalization_test_problems.h"

namespace freedog {
namespace marginalization_test {
namespace {

// ---------------------------------------------------------------------------------------
// Robust loss.

struct RobustSetup {
  std::vector<Eigen::VectorXd> x;
  std::shared_ptr<LinearResidual> prior0, odo, meas;
};
RobustSetup MakeRobustSetup(double meas_residual_norm, std::mt19937* rng) {
  RobustSetup s;
  s.x = {RandomVector(3, 1.0, rng), RandomVector(3, 1.0, rng)};
  s.prior0 = Absolute(RandomSqrtInfo(3, 2.0, rng), RandomVector(3, 1.0, rng));
  s.odo = Between(RandomSqrtInfo(3, 5.0, rng), RandomVector(3, 1.0, rng));
  // Measurement of x0 whose residual at x has the requested norm.
  const Eigen::MatrixXd W = RandomSqrtInfo(3, 3.0, rng);
  Eigen::VectorXd dir = RandomVector(3, 1.0, rng);
  dir.normalize();
  const Eigen::VectorXd z = s.x[0] - W.inverse() * (meas_residual_norm * dir);
  s.meas = Absolute(W, z);
  return s;
}
std::shared_ptr<const MarginalizationPrior> MarginalizeRobust(RobustSetup* s, const ceres::CostFunction* meas,
                                                              const ceres::LossFunction* loss) {
  Marginalizer marg;
  for (auto& v : s->x) marg.AddParameterBlock(v.data(), 3);
  marg.AddResidualBlock(s->prior0.get(), nullptr, {s->x[0].data()});
  marg.AddResidualBlock(s->odo.get(), nullptr, {s->x[0].data(), s->x[1].data()});
  marg.AddResidualBlock(meas, loss, {s->x[0].data()});
  return marg.Marginalize({s->x[0].data()});
}

TEST(MarginalizationTest, HuberInsideQuadraticRegionChangesNothing) {
  std::mt19937 rng(18);
  RobustSetup s = MakeRobustSetup(/*|r| =*/0.5, &rng);
  ceres::HuberLoss huber(1.0);  // quadratic for |r| <= 1: rho' = 1, rho'' = 0
  const auto robust = MarginalizeRobust(&s, s.meas.get(), &huber);
  const auto plain = MarginalizeRobust(&s, s.meas.get(), nullptr);
  // 1e-12: rho' = 1 exactly, so the same numbers go through the same algebra.
  EXPECT_LT(RelativeError(robust->information(), plain->information()), 1e-12);
  EXPECT_LT(RelativeError(robust->gradient(), plain->gradient()), 1e-12);
}

TEST(MarginalizationTest, HuberFarOutsideDownWeightsInformation) {
  std::mt19937 rng(19);
  RobustSetup s = MakeRobustSetup(/*|r| =*/100.0, &rng);
  ceres::HuberLoss huber(1.0);  // linear region: rho' = 1/|r| = 0.01, rho'' < 0
  const auto robust = MarginalizeRobust(&s, s.meas.get(), &huber);
  const auto plain = MarginalizeRobust(&s, s.meas.get(), nullptr);

  // rho'' < 0, so (as Ceres) the residual and Jacobian are scaled by sqrt(rho') = 0.1: the
  // same as a plain measurement with W scaled by 0.1 (same residual direction).
  const double sqrt_rho1 = std::sqrt(1.0 / 100.0);
  const LinearResidual scaled({sqrt_rho1 * s.meas->A()[0]}, sqrt_rho1 * s.meas->c());
  const auto expected = MarginalizeRobust(&s, &scaled, nullptr);
  // 1e-10 relative: identical up to round-off in the scaling.
  EXPECT_LT(RelativeError(robust->information(), expected->information()), 1e-10);
  EXPECT_LT(RelativeError(robust->gradient(), expected->gradient()), 1e-10);

  // Down-weighted in every direction: H*_plain - H*_robust is positive semi-definite
  // (Schur complements are monotone), and its trace is a clear fraction of the plain one.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(plain->information() - robust->information());
  EXPECT_GT(es.eigenvalues().minCoeff(), -1e-9 * plain->information().norm());
  EXPECT_LT(robust->information().trace(), 0.9 * plain->information().trace());
}

// rho(s) = s + s^2 has rho'' > 0 everywhere, which takes Ceres's full Triggs correction:
// H = J^T (rho' I + 2 rho'' r r^T) J, b = rho' J^T r.
class ConvexLoss : public ceres::LossFunction {
 public:
  void Evaluate(double s, double rho[3]) const override {
    rho[0] = s + s * s;
    rho[1] = 1.0 + 2.0 * s;
    rho[2] = 2.0;
  }
};

TEST(MarginalizationTest, TriggsCorrectionGivesRobustGaussNewtonHessian) {
  std::mt19937 rng(20);
  std::vector<Eigen::VectorXd> x = {RandomVector(3, 1.0, &rng)};
  const Eigen::MatrixXd W = RandomSqrtInfo(3, 2.0, &rng);
  const auto meas = Absolute(W, RandomVector(3, 1.0, &rng));
  ConvexLoss loss;
  Marginalizer marg;
  marg.AddParameterBlock(x[0].data(), 3);
  marg.AddResidualBlock(meas.get(), &loss, {x[0].data()});
  const auto prior = marg.Marginalize({});  // nothing eliminated: H* = H, b* = b
  const Eigen::VectorXd r = W * x[0] - meas->c();
  const double s = r.squaredNorm();
  const Eigen::MatrixXd H =
      W.transpose() * ((1.0 + 2.0 * s) * Eigen::MatrixXd::Identity(3, 3) + 4.0 * r * r.transpose()) * W;
  // 1e-10 relative: closed form vs the corrector's algebra, round-off only.
  EXPECT_LT(RelativeError(prior->information(), H), 1e-10);
  EXPECT_LT(RelativeError(prior->gradient(), (1.0 + 2.0 * s) * W.transpose() * r), 1e-10);
}

}  // namespace
}  // namespace marginalization_test
}  // namespace freedog
