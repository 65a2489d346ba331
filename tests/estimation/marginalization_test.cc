#include "estimation/marginalization.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <random>
#include <stdexcept>
#include <vector>

#include <ceres/ceres.h>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "estimation/state_blocks.h"
#include "kinematics/rotation.h"

namespace freedog {
namespace {

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Pose = Eigen::Matrix<double, 7, 1>;

double RelativeError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max(b.norm(), 1e-300);
}

// r = sum_k A_k x_k - c over Euclidean blocks, analytic Jacobians.
class LinearResidual : public ceres::CostFunction {
 public:
  LinearResidual(std::vector<Eigen::MatrixXd> A, Eigen::VectorXd c) : A_(std::move(A)), c_(std::move(c)) {
    set_num_residuals(static_cast<int>(c_.size()));
    for (const auto& a : A_) mutable_parameter_block_sizes()->push_back(static_cast<int>(a.cols()));
  }
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    Eigen::Map<Eigen::VectorXd> r(residuals, c_.size());
    r = -c_;
    for (size_t k = 0; k < A_.size(); ++k) {
      r += A_[k] * Eigen::Map<const Eigen::VectorXd>(x[k], A_[k].cols());
      if (jacobians != nullptr && jacobians[k] != nullptr) {
        Eigen::Map<RowMajorMatrix>(jacobians[k], A_[k].rows(), A_[k].cols()) = A_[k];
      }
    }
    return true;
  }
  const std::vector<Eigen::MatrixXd>& A() const { return A_; }
  const Eigen::VectorXd& c() const { return c_; }

 private:
  std::vector<Eigen::MatrixXd> A_;
  Eigen::VectorXd c_;
};

// A well-conditioned square-root information matrix: scale * (I + 0.3 N).
Eigen::MatrixXd RandomSqrtInfo(int n, double scale, std::mt19937* rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd W = Eigen::MatrixXd::Identity(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) W(i, j) += 0.3 * g(*rng);
  return scale * W;
}
Eigen::VectorXd RandomVector(int n, double sigma, std::mt19937* rng) {
  std::normal_distribution<double> g(0.0, sigma);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = g(*rng);
  return v;
}

struct Factor {
  std::shared_ptr<ceres::CostFunction> cost;
  std::vector<int> blocks;  // indices into the state vector
  std::shared_ptr<ceres::LossFunction> loss;
};

std::shared_ptr<LinearResidual> Absolute(const Eigen::MatrixXd& W, const Eigen::VectorXd& z) {
  return std::make_shared<LinearResidual>(std::vector<Eigen::MatrixXd>{W}, W * z);
}
std::shared_ptr<LinearResidual> Between(const Eigen::MatrixXd& W, const Eigen::VectorXd& d) {
  return std::make_shared<LinearResidual>(std::vector<Eigen::MatrixXd>{-W, W}, W * d);
}

// Linear Gaussian chain x0..x4 in R^3: prior on x0, odometry between neighbours, absolute
// measurements of x1, x3 and x4.
std::vector<Factor> MakeLinearChain(std::mt19937* rng) {
  std::vector<Factor> f;
  f.push_back({Absolute(RandomSqrtInfo(3, 10.0, rng), RandomVector(3, 1.0, rng)), {0}, nullptr});
  for (int i = 0; i < 4; ++i) {
    f.push_back({Between(RandomSqrtInfo(3, 5.0, rng), RandomVector(3, 1.0, rng)), {i, i + 1}, nullptr});
  }
  for (int i : {1, 3, 4}) {
    f.push_back({Absolute(RandomSqrtInfo(3, 2.0, rng), RandomVector(3, 2.0, rng)), {i}, nullptr});
  }
  return f;
}

std::vector<double*> Ptrs(const std::vector<int>& idx, std::vector<Eigen::VectorXd>* x) {
  std::vector<double*> p;
  for (int i : idx) p.push_back((*x)[static_cast<size_t>(i)].data());
  return p;
}
bool Touches(const Factor& f, const std::vector<int>& which) {
  for (int b : f.blocks)
    if (std::find(which.begin(), which.end(), b) != which.end()) return true;
  return false;
}

ceres::Problem::Options NotOwning() {
  ceres::Problem::Options o;
  o.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  o.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  o.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return o;
}
// Ceres stops on the cost change, which near the optimum is quadratic in the error and lost
// in round-off once |dx| ~ sqrt(eps cost / H) ~ 1e-8: too coarse to compare optima at 1e-9.
// So after the solve, Gauss-Newton steps from the exactly computed gradient (which stays
// accurate to round-off) polish the estimate until |gradient|max < 1e-12. (GN converges only
// linearly with non-zero residuals: rate ~0.5 on the reduced pose chain, hence up to 100.)
void Polish(ceres::Problem* problem, int max_steps) {
  std::vector<double*> blocks;
  problem->GetParameterBlocks(&blocks);
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  for (int s = 0; s < max_steps; ++s) {
    double cost = 0.0;
    std::vector<double> g;
    ceres::CRSMatrix crs;
    problem->Evaluate(eo, &cost, nullptr, &g, &crs);
    double g_max = 0.0;
    for (double v : g) g_max = std::max(g_max, std::abs(v));
    if (g_max < 1e-12) return;
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
    for (int r = 0; r < crs.num_rows; ++r)
      for (int k = crs.rows[static_cast<size_t>(r)]; k < crs.rows[static_cast<size_t>(r) + 1]; ++k)
        J(r, crs.cols[static_cast<size_t>(k)]) = crs.values[static_cast<size_t>(k)];
    const Eigen::VectorXd dx =
        -(J.transpose() * J).ldlt().solve(Eigen::Map<const Eigen::VectorXd>(g.data(), static_cast<int>(g.size())));
    int at = 0;
    for (double* b : blocks) {
      const ceres::Manifold* m = problem->GetManifold(b);
      const int t = problem->ParameterBlockTangentSize(b);
      const int a = problem->ParameterBlockSize(b);
      Eigen::VectorXd out(a);
      if (m != nullptr) {
        m->Plus(b, dx.data() + at, out.data());
      } else {
        out = Eigen::Map<const Eigen::VectorXd>(b, a) + dx.segment(at, t);
      }
      Eigen::Map<Eigen::VectorXd>(b, a) = out;
      at += t;
    }
  }
}
ceres::Solver::Summary SolveTight(ceres::Problem* problem) {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_QR;
  o.function_tolerance = 1e-16;
  o.gradient_tolerance = 1e-16;
  o.parameter_tolerance = 1e-16;
  o.max_num_iterations = 200;
  o.num_threads = 1;
  ceres::Solver::Summary s;
  ceres::Solve(o, problem, &s);
  Polish(problem, 100);
  return s;
}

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
// 1. Linear Gaussian chain: marginalising x0, x1 then solving = solving the full problem.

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
  // (condition number ~1e2) and the solver's termination, far below 1e-9.
  for (int i = 2; i < 5; ++i) {
    EXPECT_LT((red[static_cast<size_t>(i)] - full[static_cast<size_t>(i)]).norm(), 1e-9) << "x" << i;
  }

  // Marginal covariance of x2..x4: Schur complement of the full information = inverse of
  // the corresponding block of the full covariance. 1e-9 relative: round-off only.
  const Eigen::MatrixXd C_full =
      CeresCovariance(&full_problem, {full[2].data(), full[3].data(), full[4].data()});
  const Eigen::MatrixXd C_red =
      CeresCovariance(&red_problem, {red[2].data(), red[3].data(), red[4].data()});
  EXPECT_LT(RelativeError(C_red, C_full), 1e-9);
  std::cout << "linear chain: |dx|max ~ "
            << (red[4] - full[4]).norm() << ", covariance rel. error " << RelativeError(C_red, C_full)
            << "\n";
}

// ---------------------------------------------------------------------------------------
// 2. Chained priors: marginalising x0, then x1 with the first prior as a residual, equals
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
    if (Touches(f, {1}) && !Touches(f, {0})) second.AddResidualBlock(f.cost.get(), nullptr, Ptrs(f.blocks, &x));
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

// ---------------------------------------------------------------------------------------
// Pose-graph helpers for the nonlinear tests.

Pose MakePose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  Pose x;
  x.head<3>() = p;
  x.tail<4>() = q.normalized().coeffs();
  return x;
}
Eigen::Quaterniond Q(const Pose& x) { return Eigen::Quaterniond(x.tail<4>()); }

// r = S [R_a^T (p_b - p_a) - p_ab; 2 vec(q_ab^-1 q_a^-1 q_b)].
struct RelativePoseError {
  Eigen::Vector3d p_ab;
  Eigen::Quaterniond q_ab;
  Matrix6d sqrt_info;
  template <typename T>
  bool operator()(const T* a, const T* b, T* residual) const {
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> pa(a), pb(b);
    const Eigen::Map<const Eigen::Quaternion<T>> qa(a + 3), qb(b + 3);
    const Eigen::Quaternion<T> qa_inv = qa.conjugate();
    const Eigen::Quaternion<T> dq = q_ab.cast<T>().conjugate() * qa_inv * qb;
    Eigen::Matrix<T, 6, 1> e;
    e.template head<3>() = qa_inv * (pb - pa) - p_ab.cast<T>();
    e.template tail<3>() = T(2.0) * dq.vec();
    Eigen::Map<Eigen::Matrix<T, 6, 1>> out(residual);
    out = sqrt_info.cast<T>() * e;
    return true;
  }
};
// r = S [p - p0; 2 vec(q0^-1 q)].
struct AbsolutePoseError {
  Pose x0;
  Matrix6d sqrt_info;
  template <typename T>
  bool operator()(const T* x, T* residual) const {
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> p(x);
    const Eigen::Map<const Eigen::Quaternion<T>> q(x + 3);
    const Eigen::Quaternion<T> dq = Q(x0).cast<T>().conjugate() * q;
    Eigen::Matrix<T, 6, 1> e;
    e.template head<3>() = p - x0.head<3>().cast<T>();
    e.template tail<3>() = T(2.0) * dq.vec();
    Eigen::Map<Eigen::Matrix<T, 6, 1>> out(residual);
    out = sqrt_info.cast<T>() * e;
    return true;
  }
};

Eigen::Quaterniond SmallRotation(double sigma, std::mt19937* rng) {
  const Eigen::VectorXd w = RandomVector(3, sigma, rng);
  return QuaternionExp<double>(Eigen::Vector3d(w));
}

// 5 poses along a curving path; relative measurements (noisy, so the optimum has non-zero
// residuals) between neighbours and second neighbours; optional prior on pose 0.
struct PoseChain {
  std::vector<Pose> truth;
  std::vector<Factor> factors;
};
PoseChain MakePoseChain(bool with_prior, std::mt19937* rng) {
  PoseChain c;
  Pose x = MakePose(Eigen::Vector3d(0.1, -0.2, 0.3), Eigen::Quaterniond(0.9, 0.1, -0.2, 0.3));
  for (int i = 0; i < 5; ++i) {
    c.truth.push_back(x);
    const Eigen::Vector3d step = Eigen::Vector3d(1.0, 0.2, 0.1) + RandomVector(3, 0.2, rng);
    x = MakePose(x.head<3>() + Q(x) * step, Q(x) * SmallRotation(0.3, rng));
  }
  const Matrix6d S_rel = RandomSqrtInfo(6, 20.0, rng);
  auto relative = [&](int a, int b) {
    const Eigen::Quaterniond qa = Q(c.truth[static_cast<size_t>(a)]), qb = Q(c.truth[static_cast<size_t>(b)]);
    RelativePoseError e;
    e.p_ab = qa.conjugate() * (c.truth[static_cast<size_t>(b)].head<3>() - c.truth[static_cast<size_t>(a)].head<3>()) +
             RandomVector(3, 0.05, rng);
    e.q_ab = (qa.conjugate() * qb * SmallRotation(0.03, rng)).normalized();
    e.sqrt_info = S_rel;
    c.factors.push_back({std::make_shared<ceres::AutoDiffCostFunction<RelativePoseError, 6, 7, 7>>(
                             new RelativePoseError(e)),
                         {a, b}, nullptr});
  };
  if (with_prior) {
    AbsolutePoseError e;
    e.x0 = MakePose(c.truth[0].head<3>() + RandomVector(3, 0.05, rng), Q(c.truth[0]) * SmallRotation(0.03, rng));
    e.sqrt_info = RandomSqrtInfo(6, 30.0, rng);
    c.factors.push_back(
        {std::make_shared<ceres::AutoDiffCostFunction<AbsolutePoseError, 6, 7>>(new AbsolutePoseError(e)), {0}, nullptr});
  }
  for (int i = 0; i + 1 < 5; ++i) relative(i, i + 1);
  for (int i = 0; i + 2 < 5; ++i) relative(i, i + 2);
  return c;
}

std::vector<Pose> Perturbed(const std::vector<Pose>& poses, double sigma, std::mt19937* rng) {
  std::vector<Pose> out;
  for (const Pose& x : poses) {
    out.push_back(MakePose(x.head<3>() + RandomVector(3, sigma, rng), Q(x) * SmallRotation(sigma, rng)));
  }
  return out;
}
std::vector<double*> PosePtrs(const std::vector<int>& idx, std::vector<Pose>* x) {
  std::vector<double*> p;
  for (int i : idx) p.push_back((*x)[static_cast<size_t>(i)].data());
  return p;
}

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
std::vector<Eigen::MatrixXd> AnalyticTangentJacobians(const ceres::CostFunction& cost, const ceres::Manifold& m,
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
// 3. Nonlinear pose chain on PoseManifold.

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
  // |gradient| < 1e-12, see Polish), leaving round-off ~1e-13.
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
  // PoseManifold::Plus. 1e-6 relative: h = 1e-5 gives O(h^2) ~ 1e-10 truncation and
  // ~1e-11 round-off; the analytic Jacobian is exact at x = x_lin.
  for (int i = 1; i < 5; ++i) x[static_cast<size_t>(i)] = optimum[static_cast<size_t>(i)];
  {
    const auto A = AnalyticTangentJacobians(*prior_cost, manifold, prior->blocks());
    for (size_t k = 0; k < 2; ++k) {
      const Eigen::MatrixXd N = NumericalTangentJacobian(*prior_cost, manifold, prior->blocks(), k, 1e-5);
      EXPECT_LT(RelativeError(A[k], N), 1e-6) << "block " << k;
      std::cout << "prior Jacobian at x_lin, block " << k << ": rel. error " << RelativeError(A[k], N) << "\n";
    }
  }
  // Away from x_lin: translation-only displacement keeps the Jacobian exact (the Minus is a
  // plain difference there), a rotation of 1e-3 rad makes it first-order, error ~ |dphi|/2
  // (the omitted Jr^-1(dphi)); bound 1e-3 for |dphi| = 1.7e-3.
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
    if (Touches(f, {1}) && !Touches(f, {0})) second.AddResidualBlock(f.cost.get(), nullptr, PosePtrs(f.blocks, &x));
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
// 4. Rank deficiency.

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
  // < 1e-8 (central differences of the orbit with eps = 1e-6 are exact to ~1e-12).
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
// 5. Robust loss.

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

// ---------------------------------------------------------------------------------------
// Timing: a window-sized problem of 42 tangent dims (3 poses, 2 speed-bias blocks,
// 2 footholds), marginalising the oldest pose + speed-bias (15 dims).

struct FootholdError {
  Eigen::Vector3d f_b;  // foothold seen in the body frame
  template <typename T>
  bool operator()(const T* pose, const T* f, T* residual) const {
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> p(pose), fw(f);
    const Eigen::Map<const Eigen::Quaternion<T>> q(pose + 3);
    Eigen::Map<Eigen::Matrix<T, 3, 1>> out(residual);
    out = T(100.0) * (q.conjugate() * (fw - p) - f_b.cast<T>());
    return true;
  }
};

TEST(MarginalizationTest, FortyDimensionalMarginalizationTiming) {
  std::mt19937 rng(21);
  PoseManifold manifold;
  const PoseChain chain = MakePoseChain(/*with_prior=*/true, &rng);
  std::vector<Pose> poses = {chain.truth[0], chain.truth[1], chain.truth[2]};
  std::vector<Eigen::VectorXd> sb = {RandomVector(9, 1.0, &rng), RandomVector(9, 1.0, &rng)};
  std::vector<Eigen::VectorXd> feet = {RandomVector(3, 1.0, &rng), RandomVector(3, 1.0, &rng)};

  Marginalizer marg;
  for (auto& p : poses) marg.AddParameterBlock(p.data(), kPoseSize, &manifold);
  for (auto& v : sb) marg.AddParameterBlock(v.data(), kSpeedBiasSize);
  for (auto& v : feet) marg.AddParameterBlock(v.data(), kFootholdSize);
  std::vector<std::shared_ptr<ceres::CostFunction>> keep;
  for (const Factor& f : chain.factors) {
    if (f.blocks.size() == 1 || (f.blocks[0] < 3 && f.blocks[1] < 3)) {
      keep.push_back(f.cost);
      marg.AddResidualBlock(f.cost.get(), nullptr, PosePtrs(f.blocks, &poses));
    }
  }
  // IMU-like factor: a dense 15-row linear residual over sb0, sb1 stands in for it.
  auto imu = std::make_shared<LinearResidual>(
      std::vector<Eigen::MatrixXd>{RandomSqrtInfo(15, 3.0, &rng).leftCols(9), RandomSqrtInfo(15, 3.0, &rng).leftCols(9)},
      RandomVector(15, 1.0, &rng));
  keep.push_back(imu);
  marg.AddResidualBlock(imu.get(), nullptr, {sb[0].data(), sb[1].data()});
  // A previous prior over everything Euclidean (dense).
  auto old_prior = std::make_shared<LinearResidual>(
      std::vector<Eigen::MatrixXd>{RandomSqrtInfo(24, 1.0, &rng).leftCols(9), RandomSqrtInfo(24, 1.0, &rng).leftCols(9),
                                   RandomSqrtInfo(24, 1.0, &rng).leftCols(3), RandomSqrtInfo(24, 1.0, &rng).leftCols(3)},
      RandomVector(24, 1.0, &rng));
  keep.push_back(old_prior);
  marg.AddResidualBlock(old_prior.get(), nullptr, {sb[0].data(), sb[1].data(), feet[0].data(), feet[1].data()});
  ceres::HuberLoss huber(0.5);
  for (int p = 0; p < 3; ++p) {
    for (int f = 0; f < 2; ++f) {
      FootholdError e;
      e.f_b = Q(poses[static_cast<size_t>(p)]).conjugate() * (feet[static_cast<size_t>(f)] - poses[static_cast<size_t>(p)].head<3>()) +
              RandomVector(3, 0.01, &rng);
      auto c = std::make_shared<ceres::AutoDiffCostFunction<FootholdError, 3, 7, 3>>(new FootholdError(e));
      keep.push_back(c);
      marg.AddResidualBlock(c.get(), &huber, {poses[static_cast<size_t>(p)].data(), feet[static_cast<size_t>(f)].data()});
    }
  }

  const std::vector<double*> gone = {poses[0].data(), sb[0].data()};
  auto prior = marg.Marginalize(gone);
  ASSERT_EQ(prior->tangent_size() + 15, 42);
  EXPECT_TRUE(prior->information().allFinite());

  constexpr int kRuns = 200;
  std::vector<double> us;
  for (int i = 0; i < kRuns; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    prior = marg.Marginalize(gone);
    const auto t1 = std::chrono::steady_clock::now();
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  std::sort(us.begin(), us.end());
  const double median = us[us.size() / 2];
  std::cout << "42-dim marginalisation (15 eliminated, 27 kept, rank " << prior->rank()
            << "): median " << median << " us, min " << us.front() << " us\n";
  RecordProperty("median_us", std::to_string(median));
  // Target 300 us in Release; the bound is loose because the test shares cores with other
  // builds (and may be compiled without optimisation).
  EXPECT_LT(median, 5000.0);
}

}  // namespace
}  // namespace freedog
