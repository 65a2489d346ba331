// Marginalisation of old states of a sliding window into a Gaussian prior.
//
// When a sliding-window estimator drops its oldest states it must not simply delete their
// factors: that throws away what they said about the states that remain. The sliding
// window filter (Sibley et al. 2010) instead linearises every factor touching the states to
// be dropped, x_m, at the current estimate and eliminates x_m from the Gauss-Newton system
// by the Schur complement:
//
//   [H_mm H_mr] [dx_m]   [b_m]          H* = H_rr - H_rm H_mm^+ H_mr
//   [H_rm H_rr] [dx_r] = [b_r]   ->     b* = b_r  - H_rm H_mm^+ b_m
//
// (H = J^T J, b = J^T r), which is exactly the information the dropped factors carried
// about the remaining states x_r, to first order. The result is re-expressed as a
// least-squares factor r(x) = r0 + J (x [-] x_lin) with J^T J = H*, J^T r0 = b*, so that it
// enters the next Ceres problem like any other residual (Leutenegger et al. 2015, OKVIS,
// Sec. IV-C; Qin et al. 2018, VINS-Mono, Sec. VI-D). Its Jacobian stays fixed at the
// linearisation point (first-estimate Jacobians), which keeps the unobservable directions
// (the yaw / position gauge) unobservable instead of letting re-linearisation invent
// information along them.
//
// Eigenvalue threshold: both H_mm (to invert it) and H* (to take its square root) are
// eigen-decomposed, and eigenvalues lambda with
//     lambda <= max(eigenvalue_threshold, relative_eigenvalue_threshold * lambda_max)
// are treated as zero. eigenvalue_threshold is ABSOLUTE (units of information, 1/unit^2 of
// the tangent coordinates), as VINS-Mono's eps = 1e-8; the relative floor catches round-off
// in gauge directions when the information is large (round-off in lambda is about
// 1e-16 * lambda_max, so the default 1e-12 sits well above it and well below any real
// information ratio in this estimator).
//
// Robust losses are applied to first order exactly as Ceres's internal Corrector does it:
// the Triggs et al. (2000) second-order correction where rho'' > 0, and the plain
// sqrt(rho') scaling of residual and Jacobian where rho'' <= 0 (the outlier region of
// Huber, Cauchy, ...). Either way the gradient is rho' J^T r, so the prior's gradient
// matches what the solver saw.
#ifndef FREEDOG_ESTIMATION_MARGINALIZATION_H_
#define FREEDOG_ESTIMATION_MARGINALIZATION_H_

#include <memory>
#include <unordered_map>
#include <vector>

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <Eigen/Core>

namespace freedog {

struct MarginalizationOptions {
  // Absolute eigenvalue floor (information units): eigenvalues of H_mm and of the
  // Schur-complemented H* at or below it are treated as zero (unobservable directions, e.g.
  // the yaw / position gauge). Same default as VINS-Mono.
  double eigenvalue_threshold = 1e-8;
  // Relative floor: eigenvalues <= relative_eigenvalue_threshold * lambda_max are also zero.
  // Guards against round-off in gauge directions when lambda_max is large.
  double relative_eigenvalue_threshold = 1e-12;

  // The fields for datasets/options_io.h (YAML, --set, the options record).
  template <typename Visitor>
  void VisitFields(Visitor& v) {
    v.Field("eigenvalue_threshold", eigenvalue_threshold,
            "absolute eigenvalue floor of the prior's information");
    v.Field("relative_eigenvalue_threshold", relative_eigenvalue_threshold,
            "eigenvalue floor relative to the largest");
  }
};

namespace internal {
struct MarginalizationPriorData;
}  // namespace internal

// The Gaussian prior left on the kept blocks. Immutable once made; cost functions made
// from it share its data, so it may be released while a Problem still uses them.
class MarginalizationPrior {
 public:
  explicit MarginalizationPrior(std::shared_ptr<const internal::MarginalizationPriorData> data);

  // The kept blocks, in the order the cost function takes them.
  const std::vector<double*>& blocks() const;
  int tangent_size() const;  // total tangent dimension of blocks()
  // Rank kept after thresholding = number of residuals of the cost function (at least 1:
  // a rank-0 prior gives a single identically zero residual, since Ceres needs one).
  int rank() const;

  // A new ceres::CostFunction over blocks() (the caller, e.g. a Problem, owns it; it shares
  // this prior's data):  r(x) = r0 + J (x [-] x_lin), [-] = Manifold::Minus per block
  // (plain difference for Euclidean blocks). Ambient Jacobian of block k:
  // J_k * MinusJacobian(x_k). This is the derivative of Minus(y, x_k) at y = x_k rather than
  // of Minus(x_k, x_lin_k): exact at x_k = x_lin_k and for Euclidean blocks, first order in
  // |x_k [-] x_lin_k| otherwise (for PoseManifold it omits the inverse right Jacobian
  // Jr^-1(dphi)). Since MinusJacobian * PlusJacobian = I, the tangent Jacobian the solver
  // sees is exactly the fixed J_k (first-estimate Jacobian, as OKVIS and VINS-Mono).
  ceres::CostFunction* MakeCostFunction() const;

  // H* and b* in the tangent coordinates at the linearisation point, blocks in blocks()
  // order, after thresholding (information() = J^T J, gradient() = J^T r0 exactly, i.e. b*
  // projected onto the range of H*, shifted to the linearisation point where
  // Marginalizer::SetLinearizationPoint moved it).
  const Eigen::MatrixXd& information() const;
  const Eigen::VectorXd& gradient() const;
  // The ambient values of blocks() at linearisation (their values when marginalised, or
  // those given to Marginalizer::SetLinearizationPoint), concatenated in blocks() order.
  const Eigen::VectorXd& linearization_point() const;

  // Offset of a kept block in the tangent vector; -1 if not kept.
  int TangentOffset(const double* block) const;

 private:
  std::shared_ptr<const internal::MarginalizationPriorData> data_;
};

// The information H carries on rows [start, start + size) once every other row is eliminated
// by Schur complement, H_bb - H_bo H_oo^-1 H_ob, after Jacobi scaling and with a damping of
// 1e-10 (scaled units) on H_oo, so that directions nothing observes (a window's gauge) are
// removed instead of failing the factorisation. Symmetric. For excitation tests; the prior
// of a marginalisation uses Marginalizer's thresholded pseudo-inverse.
Eigen::MatrixXd InformationOnRows(const Eigen::MatrixXd& H, int start, int size);

class Marginalizer {
 public:
  explicit Marginalizer(const MarginalizationOptions& options = {});

  // Declares a parameter block: its ambient size and manifold (nullptr = Euclidean). The
  // manifold is not owned and must outlive the Marginalizer and any prior it makes.
  // Re-declaring a block replaces its size and manifold. Throws std::invalid_argument on a
  // null block, a non-positive size, or a manifold whose ambient size differs.
  void AddParameterBlock(double* block, int ambient_size, const ceres::Manifold* manifold = nullptr);

  // Expresses the prior about `value` (ambient, block's size; not owned, alive until
  // Marginalize returns) for this block if it is kept, instead of about its current value:
  // its first estimate, where the residuals' Jacobians with respect to it were evaluated
  // (first_estimate_jacobians.h), so that the prior's linearisation point is the point of
  // its null space. The residuals are still evaluated at the current value; the prior's
  // offset is shifted to first order, r0 <- r0 - J (x [-] value), so that it predicts the
  // same residual there. The block must be declared first.
  void SetLinearizationPoint(const double* block, const double* value);

  // A residual to fold into the prior. Not owned; must stay alive until Marginalize
  // returns. loss may be nullptr. Every block must have been declared (checked by
  // Marginalize). Add only the residuals that touch a block to be marginalised (plus
  // nothing that also stays in the next problem), else its information is counted twice.
  void AddResidualBlock(const ceres::CostFunction* cost, const ceres::LossFunction* loss,
                        const std::vector<double*>& blocks);

  // Linearises every residual at the blocks' current values (tangent Jacobians = ambient
  // Jacobian * PlusJacobian; robust losses as Ceres's Corrector, see the file comment),
  // forms H = J^T J, b = J^T r over all touched blocks, eliminates the blocks in
  // `marginalize` by the Schur complement and returns the prior on the remaining touched
  // blocks (in declaration order). Declared blocks in `marginalize` that no residual
  // touches are ignored. Throws std::invalid_argument on an undeclared block (in a residual
  // or in `marginalize`), a residual whose block sizes do not match the declarations, a
  // block repeated within one residual, or a residual evaluation failure (false returned or
  // non-finite values).
  std::shared_ptr<const MarginalizationPrior> Marginalize(const std::vector<double*>& marginalize) const;

 private:
  struct Block {
    double* data;
    int ambient_size;
    int tangent_size;
    const ceres::Manifold* manifold;
  };
  struct Residual {
    const ceres::CostFunction* cost;
    const ceres::LossFunction* loss;
    std::vector<double*> blocks;
  };

  MarginalizationOptions options_;
  std::vector<Block> blocks_;                                              // declaration order
  std::unordered_map<const double*, int> block_index_;                     // data -> index into blocks_
  std::unordered_map<const double*, const double*> linearization_points_;  // block -> value
  std::vector<Residual> residuals_;
};

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_MARGINALIZATION_H_
