// First-estimate Jacobians (FEJ; Huang, Mourikis and Roumeliotis, "Observability-based rules
// for designing consistent EKF SLAM estimators", IJRR 2010; Dong-Si and Mourikis, "Consistency
// analysis for sliding-window visual odometry", ICRA 2012).
//
// Legs and IMU leave four directions of the sliding window unobservable: a translation of
// the whole trajectory with its footholds, and a rotation of it about the world vertical
// (yaw). Every factor is invariant under them, so at any single linearisation point its
// Jacobian annihilates them. The marginal prior, however, keeps the Jacobians of the states
// it holds at the point where they were marginalised, while the factors that still join
// those states were relinearised at every later estimate: the yaw direction of a node or a
// foothold depends on its position (dp = e_z x p), so the prior's null space and the
// factors' no longer coincide, and the window gains yaw information (and through the lever
// arm position information) that no measurement supplied. The reported covariance then
// shrinks in directions that should keep growing.
//
// The remedy is to evaluate every Jacobian with respect to a state held by the prior at one
// point, the state's first estimate: the value it had when it first entered the prior. The
// residual is still evaluated at the current estimate, so the solver moves the state as
// before; only the linearisation used for the normal equations, the covariance and the next
// marginalisation is fixed. This wrapper does that for any cost function: Jacobians of all
// its blocks at the point where the blocks with a first estimate take it (the others their
// current value), re-expressed for Ceres so that its tangent Jacobian is exactly the one at
// the first estimate (the same MinusJacobian construction as the marginal prior's).
#ifndef FREEDOG_ESTIMATION_FIRST_ESTIMATE_JACOBIANS_H_
#define FREEDOG_ESTIMATION_FIRST_ESTIMATE_JACOBIANS_H_

#include <vector>

#include <ceres/cost_function.h>
#include <ceres/manifold.h>

namespace freedog {

class FirstEstimateCostFunction : public ceres::CostFunction {
 public:
  // cost: not owned, must outlive this. first_estimates[k]: ambient values of block k at
  // which the Jacobians are evaluated (nullptr: the block's current value); not owned, must
  // stay unchanged while this is used. manifolds[k]: block k's manifold (nullptr: Euclidean).
  // Both vectors have one entry per parameter block of cost.
  FirstEstimateCostFunction(const ceres::CostFunction* cost, std::vector<const double*> first_estimates,
                            std::vector<const ceres::Manifold*> manifolds);

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  const ceres::CostFunction* cost_;
  std::vector<const double*> first_estimates_;
  std::vector<const ceres::Manifold*> manifolds_;
};

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_FIRST_ESTIMATE_JACOBIANS_H_
