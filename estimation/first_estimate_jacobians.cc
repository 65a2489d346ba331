#include "estimation/first_estimate_jacobians.h"

#include <stdexcept>
#include <utility>

#include <Eigen/Core>

namespace freedog {
namespace {

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

}  // namespace

FirstEstimateCostFunction::FirstEstimateCostFunction(const ceres::CostFunction* cost,
                                                     std::vector<const double*> first_estimates,
                                                     std::vector<const ceres::Manifold*> manifolds)
    : cost_(cost), first_estimates_(std::move(first_estimates)), manifolds_(std::move(manifolds)) {
  if (cost_ == nullptr) throw std::invalid_argument("FirstEstimateCostFunction: null cost function");
  const size_t n = cost_->parameter_block_sizes().size();
  if (first_estimates_.size() != n || manifolds_.size() != n)
    throw std::invalid_argument("FirstEstimateCostFunction: one first estimate and manifold per block");
  for (size_t k = 0; k < n; ++k) {
    if (manifolds_[k] != nullptr && manifolds_[k]->AmbientSize() != cost_->parameter_block_sizes()[k])
      throw std::invalid_argument("FirstEstimateCostFunction: manifold size differs from its block's");
  }
  set_num_residuals(cost_->num_residuals());
  *mutable_parameter_block_sizes() = cost_->parameter_block_sizes();
}

bool FirstEstimateCostFunction::Evaluate(double const* const* parameters, double* residuals,
                                         double** jacobians) const {
  // The residual at the current estimate.
  if (!cost_->Evaluate(parameters, residuals, nullptr)) return false;
  if (jacobians == nullptr) return true;

  // The Jacobians at the first estimates (residuals there are discarded).
  const size_t n = first_estimates_.size();
  const int rows = num_residuals();
  std::vector<const double*> at(n);
  for (size_t k = 0; k < n; ++k) at[k] = first_estimates_[k] != nullptr ? first_estimates_[k] : parameters[k];
  Eigen::VectorXd scratch_residuals(rows);
  if (!cost_->Evaluate(at.data(), scratch_residuals.data(), jacobians)) return false;

  // For a manifold block with a first estimate x0, the tangent Jacobian at x0 is
  // A(x0) PlusJacobian(x0); Ceres multiplies what is returned by PlusJacobian(x), so return
  // A(x0) PlusJacobian(x0) MinusJacobian(x) (MinusJacobian(x) PlusJacobian(x) = I).
  for (size_t k = 0; k < n; ++k) {
    if (jacobians[k] == nullptr || first_estimates_[k] == nullptr || manifolds_[k] == nullptr) continue;
    const ceres::Manifold& m = *manifolds_[k];
    const int a = m.AmbientSize();
    const int t = m.TangentSize();
    RowMajorMatrix plus(a, t), minus(t, a);
    if (!m.PlusJacobian(first_estimates_[k], plus.data())) return false;
    if (!m.MinusJacobian(parameters[k], minus.data())) return false;
    Eigen::Map<RowMajorMatrix> jac(jacobians[k], rows, a);
    const RowMajorMatrix tangent = jac * plus;
    jac.noalias() = tangent * minus;
  }
  return true;
}

}  // namespace freedog
