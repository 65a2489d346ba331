// Problems shared by the marginalisation tests (marginalization_*_test.cc) and
// tests/bench/bench_marginalization.cc: linear residuals over Euclidean blocks, a noisy pose
// chain on PoseManifold, and the window-sized problem of 42 tangent dimensions. Randomised
// from a std::mt19937 the caller seeds, so that every test builds the same numbers.
#ifndef FREEDOG_TESTS_ESTIMATION_MARGINALIZATION_TEST_PROBLEMS_H_
#define FREEDOG_TESTS_ESTIMATION_MARGINALIZATION_TEST_PROBLEMS_H_

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <utility>
#include <vector>

#include <ceres/ceres.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimation/marginalization.h"
#include "estimation/state_blocks.h"
#include "kinematics/rotation.h"

namespace freedog {
namespace marginalization_test {

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Pose = Eigen::Matrix<double, 7, 1>;

inline double RelativeError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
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
inline Eigen::MatrixXd RandomSqrtInfo(int n, double scale, std::mt19937* rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd W = Eigen::MatrixXd::Identity(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) W(i, j) += 0.3 * g(*rng);
  return scale * W;
}
inline Eigen::VectorXd RandomVector(int n, double sigma, std::mt19937* rng) {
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

inline std::shared_ptr<LinearResidual> Absolute(const Eigen::MatrixXd& W, const Eigen::VectorXd& z) {
  return std::make_shared<LinearResidual>(std::vector<Eigen::MatrixXd>{W}, W * z);
}
inline std::shared_ptr<LinearResidual> Between(const Eigen::MatrixXd& W, const Eigen::VectorXd& d) {
  return std::make_shared<LinearResidual>(std::vector<Eigen::MatrixXd>{-W, W}, W * d);
}

// Linear Gaussian chain x0..x4 in R^3: prior on x0, odometry between neighbours, absolute
// measurements of x1, x3 and x4.
inline std::vector<Factor> MakeLinearChain(std::mt19937* rng) {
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

inline std::vector<double*> Ptrs(const std::vector<int>& idx, std::vector<Eigen::VectorXd>* x) {
  std::vector<double*> p;
  for (int i : idx) p.push_back((*x)[static_cast<size_t>(i)].data());
  return p;
}
inline bool Touches(const Factor& f, const std::vector<int>& which) {
  for (int b : f.blocks)
    if (std::find(which.begin(), which.end(), b) != which.end()) return true;
  return false;
}

inline ceres::Problem::Options NotOwning() {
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
inline void Polish(ceres::Problem* problem, int max_steps) {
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
        -(J.transpose() * J)
             .ldlt()
             .solve(Eigen::Map<const Eigen::VectorXd>(g.data(), static_cast<int>(g.size())));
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
inline ceres::Solver::Summary SolveTight(ceres::Problem* problem) {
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

// ---------------------------------------------------------------------------------------
// Pose-graph helpers for the nonlinear tests.

inline Pose MakePose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  Pose x;
  x.head<3>() = p;
  x.tail<4>() = q.normalized().coeffs();
  return x;
}
inline Eigen::Quaterniond Q(const Pose& x) { return Eigen::Quaterniond(x.tail<4>()); }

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

inline Eigen::Quaterniond SmallRotation(double sigma, std::mt19937* rng) {
  const Eigen::VectorXd w = RandomVector(3, sigma, rng);
  return QuaternionExp<double>(Eigen::Vector3d(w));
}

// 5 poses along a curving path; relative measurements (noisy, so the optimum has non-zero
// residuals) between neighbours and second neighbours; optional prior on pose 0.
struct PoseChain {
  std::vector<Pose> truth;
  std::vector<Factor> factors;
};
inline PoseChain MakePoseChain(bool with_prior, std::mt19937* rng) {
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
    e.p_ab = qa.conjugate() *
                 (c.truth[static_cast<size_t>(b)].head<3>() - c.truth[static_cast<size_t>(a)].head<3>()) +
             RandomVector(3, 0.05, rng);
    e.q_ab = (qa.conjugate() * qb * SmallRotation(0.03, rng)).normalized();
    e.sqrt_info = S_rel;
    c.factors.push_back(
        {std::make_shared<ceres::AutoDiffCostFunction<RelativePoseError, 6, 7, 7>>(new RelativePoseError(e)),
         {a, b},
         nullptr});
  };
  if (with_prior) {
    AbsolutePoseError e;
    e.x0 =
        MakePose(c.truth[0].head<3>() + RandomVector(3, 0.05, rng), Q(c.truth[0]) * SmallRotation(0.03, rng));
    e.sqrt_info = RandomSqrtInfo(6, 30.0, rng);
    c.factors.push_back(
        {std::make_shared<ceres::AutoDiffCostFunction<AbsolutePoseError, 6, 7>>(new AbsolutePoseError(e)),
         {0},
         nullptr});
  }
  for (int i = 0; i + 1 < 5; ++i) relative(i, i + 1);
  for (int i = 0; i + 2 < 5; ++i) relative(i, i + 2);
  return c;
}

inline std::vector<Pose> Perturbed(const std::vector<Pose>& poses, double sigma, std::mt19937* rng) {
  std::vector<Pose> out;
  for (const Pose& x : poses) {
    out.push_back(MakePose(x.head<3>() + RandomVector(3, sigma, rng), Q(x) * SmallRotation(sigma, rng)));
  }
  return out;
}
inline std::vector<double*> PosePtrs(const std::vector<int>& idx, std::vector<Pose>* x) {
  std::vector<double*> p;
  for (int i : idx) p.push_back((*x)[static_cast<size_t>(i)].data());
  return p;
}

// ---------------------------------------------------------------------------------------
// A window-sized problem of 42 tangent dims (3 poses, 2 speed-bias blocks, 2 footholds),
// marginalising the oldest pose + speed-bias (15 dims) and keeping 27. Built in place (the
// Marginalizer holds pointers into the members), so neither copied nor moved.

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

struct WindowProblem {
  static constexpr int kTangentSize = 42;
  static constexpr int kEliminatedSize = 15;  // pose 0 (6) + speed-bias 0 (9)

  WindowProblem() {
    std::mt19937 rng(21);
    const PoseChain chain = MakePoseChain(/*with_prior=*/true, &rng);
    poses = {chain.truth[0], chain.truth[1], chain.truth[2]};
    sb = {RandomVector(9, 1.0, &rng), RandomVector(9, 1.0, &rng)};
    feet = {RandomVector(3, 1.0, &rng), RandomVector(3, 1.0, &rng)};

    for (auto& p : poses) marg.AddParameterBlock(p.data(), kPoseSize, &manifold);
    for (auto& v : sb) marg.AddParameterBlock(v.data(), kSpeedBiasSize);
    for (auto& v : feet) marg.AddParameterBlock(v.data(), kFootholdSize);
    for (const Factor& f : chain.factors) {
      if (f.blocks.size() == 1 || (f.blocks[0] < 3 && f.blocks[1] < 3)) {
        keep.push_back(f.cost);
        marg.AddResidualBlock(f.cost.get(), nullptr, PosePtrs(f.blocks, &poses));
      }
    }
    // IMU-like factor: a dense 15-row linear residual over sb0, sb1 stands in for it.
    auto imu = std::make_shared<LinearResidual>(
        std::vector<Eigen::MatrixXd>{RandomSqrtInfo(15, 3.0, &rng).leftCols(9),
                                     RandomSqrtInfo(15, 3.0, &rng).leftCols(9)},
        RandomVector(15, 1.0, &rng));
    keep.push_back(imu);
    marg.AddResidualBlock(imu.get(), nullptr, {sb[0].data(), sb[1].data()});
    // A previous prior over everything Euclidean (dense).
    auto old_prior = std::make_shared<LinearResidual>(
        std::vector<Eigen::MatrixXd>{
            RandomSqrtInfo(24, 1.0, &rng).leftCols(9), RandomSqrtInfo(24, 1.0, &rng).leftCols(9),
            RandomSqrtInfo(24, 1.0, &rng).leftCols(3), RandomSqrtInfo(24, 1.0, &rng).leftCols(3)},
        RandomVector(24, 1.0, &rng));
    keep.push_back(old_prior);
    marg.AddResidualBlock(old_prior.get(), nullptr,
                          {sb[0].data(), sb[1].data(), feet[0].data(), feet[1].data()});
    for (int p = 0; p < 3; ++p) {
      for (int f = 0; f < 2; ++f) {
        FootholdError e;
        e.f_b = Q(poses[static_cast<size_t>(p)]).conjugate() *
                    (feet[static_cast<size_t>(f)] - poses[static_cast<size_t>(p)].head<3>()) +
                RandomVector(3, 0.01, &rng);
        auto c = std::make_shared<ceres::AutoDiffCostFunction<FootholdError, 3, 7, 3>>(new FootholdError(e));
        keep.push_back(c);
        marg.AddResidualBlock(c.get(), &huber,
                              {poses[static_cast<size_t>(p)].data(), feet[static_cast<size_t>(f)].data()});
      }
    }
    gone = {poses[0].data(), sb[0].data()};
  }
  WindowProblem(const WindowProblem&) = delete;
  WindowProblem& operator=(const WindowProblem&) = delete;

  PoseManifold manifold;
  ceres::HuberLoss huber{0.5};
  std::vector<Pose> poses;
  std::vector<Eigen::VectorXd> sb, feet;
  std::vector<std::shared_ptr<ceres::CostFunction>> keep;  // the residuals marg refers to
  Marginalizer marg;
  std::vector<double*> gone;  // pose 0, speed-bias 0
};

}  // namespace marginalization_test
}  // namespace freedog

#endif  // FREEDOG_TESTS_ESTIMATION_MARGINALIZATION_TEST_PROBLEMS_H_
