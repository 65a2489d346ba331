// Numerical check of a cost function's Jacobians on the blocks' tangent spaces: Ceres's
// GradientChecker supplies the central-difference and the user Jacobians, and the error is
// taken relative to the largest entry of each block's Jacobian, so that entries that are
// zero analytically (and 1e-13 numerically) do not count as 100 % errors.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include <ceres/gradient_checker.h>

namespace freedog {

struct JacobianCheck {
  bool evaluated = false;
  double max_relative_error = 0.0;  // max |J - J_num| / max |J_num| over blocks
  std::string log;
};

inline JacobianCheck CheckJacobians(const ceres::CostFunction& cost,
                                    const std::vector<const ceres::Manifold*>& manifolds,
                                    const double* const* parameters) {
  JacobianCheck out;
  ceres::GradientChecker checker(&cost, &manifolds, ceres::NumericDiffOptions());
  ceres::GradientChecker::ProbeResults results;
  checker.Probe(parameters, 1e300, &results);  // the tolerance is applied below
  out.evaluated = results.return_value;
  out.log = results.error_log;
  for (size_t k = 0; k < results.local_jacobians.size(); ++k) {
    const auto& J = results.local_jacobians[k];
    const auto& N = results.local_numeric_jacobians[k];
    const double scale = std::max(1e-12, N.cwiseAbs().maxCoeff());
    out.max_relative_error = std::max(out.max_relative_error, (J - N).cwiseAbs().maxCoeff() / scale);
  }
  return out;
}

}  // namespace freedog
