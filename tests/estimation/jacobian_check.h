// Numerical check of a cost function's Jacobians on the blocks' tangent spaces: the
// cost's own (analytic or autodiff) ambient Jacobians times each manifold's PlusJacobian,
// against central differences through Manifold::Plus with step h. The error is taken
// relative to the largest entry of each block's numerical Jacobian, so that entries that are
// zero analytically (and 1e-13 numerically) do not count as 100 % errors.
#ifndef FREEDOG_TESTS_ESTIMATION_JACOBIAN_CHECK_H_
#define FREEDOG_TESTS_ESTIMATION_JACOBIAN_CHECK_H_

#include <algorithm>
#include <string>
#include <vector>

#include <ceres/cost_function.h>
#include <ceres/manifold.h>
#include <Eigen/Core>

namespace freedog {

struct JacobianCheck {
  bool evaluated = false;
  double max_relative_error = 0.0;  // max |J - J_num| / max |J_num| over blocks
  std::string log;
};

inline JacobianCheck CheckJacobians(const ceres::CostFunction& cost,
                                    const std::vector<const ceres::Manifold*>& manifolds,
                                    const double* const* parameters, double h = 1e-6) {
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  JacobianCheck out;
  const int m = cost.num_residuals();
  const std::vector<int32_t>& sizes = cost.parameter_block_sizes();
  std::vector<RowMatrix> ambient(sizes.size());
  std::vector<double*> jac(sizes.size());
  for (size_t k = 0; k < sizes.size(); ++k) {
    ambient[k].resize(m, sizes[k]);
    jac[k] = ambient[k].data();
  }
  Eigen::VectorXd r0(m);
  if (!cost.Evaluate(parameters, r0.data(), jac.data())) {
    out.log = "cost function evaluation failed";
    return out;
  }
  out.evaluated = true;
  std::vector<std::vector<double>> x(sizes.size());
  std::vector<const double*> p(sizes.size());
  for (size_t k = 0; k < sizes.size(); ++k) {
    x[k].assign(parameters[k], parameters[k] + sizes[k]);
    p[k] = x[k].data();
  }
  for (size_t k = 0; k < sizes.size(); ++k) {
    const ceres::Manifold* manifold = k < manifolds.size() ? manifolds[k] : nullptr;
    const int n = manifold ? manifold->TangentSize() : sizes[k];
    RowMatrix plus = RowMatrix::Identity(sizes[k], n);
    if (manifold) manifold->PlusJacobian(parameters[k], plus.data());
    const Eigen::MatrixXd J = ambient[k] * plus;
    Eigen::MatrixXd N(m, n);
    for (int i = 0; i < n; ++i) {
      Eigen::VectorXd d = Eigen::VectorXd::Zero(n), rp(m), rm(m);
      for (int sign : {1, -1}) {
        d[i] = sign * h;
        if (manifold) {
          manifold->Plus(parameters[k], d.data(), x[k].data());
        } else {
          for (int j = 0; j < n; ++j) x[k][j] = parameters[k][j] + d[j];
        }
        cost.Evaluate(p.data(), (sign > 0 ? rp : rm).data(), nullptr);
      }
      x[k].assign(parameters[k], parameters[k] + sizes[k]);
      N.col(i) = (rp - rm) / (2.0 * h);
    }
    const double scale = std::max(1e-12, N.cwiseAbs().maxCoeff());
    out.max_relative_error = std::max(out.max_relative_error, (J - N).cwiseAbs().maxCoeff() / scale);
  }
  return out;
}

}  // namespace freedog

#endif  // FREEDOG_TESTS_ESTIMATION_JACOBIAN_CHECK_H_
