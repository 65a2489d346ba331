#include "estimation/marginalization.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace freedog {
namespace internal {

// Everything a prior and its cost functions need; shared so that a cost function owned by
// a ceres::Problem stays valid after the MarginalizationPrior handle is released.
struct MarginalizationPriorData {
  std::vector<double*> blocks;
  std::vector<int> ambient_sizes;
  std::vector<int> tangent_sizes;
  std::vector<int> ambient_offsets;  // into x_lin
  std::vector<int> tangent_offsets;  // into the tangent vector / columns of J
  std::vector<const ceres::Manifold*> manifolds;
  std::unordered_map<const double*, int> tangent_offset_of;
  int tangent_size = 0;
  int rank = 0;
  int max_minus_jacobian_size = 0;  // largest tangent * ambient over manifold blocks
  Eigen::VectorXd x_lin;            // ambient, concatenated
  Eigen::MatrixXd J;                // rows x tangent_size (rows = max(rank, 1))
  Eigen::VectorXd r0;
  Eigen::MatrixXd information;  // J^T J
  Eigen::VectorXd gradient;     // J^T r0
};

}  // namespace internal

namespace {

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Scratch memory for Evaluate, which Ceres may call from several threads at once (so no
// shared mutable buffer) and many times per solve (so no heap allocation when small).
class Scratch {
 public:
  explicit Scratch(int size) {
    if (size > kStackSize) heap_.reset(new double[static_cast<size_t>(size)]);
  }
  double* data() { return heap_ ? heap_.get() : stack_; }

 private:
  static constexpr int kStackSize = 256;
  double stack_[kStackSize];
  std::unique_ptr<double[]> heap_;
};

class PriorCostFunction : public ceres::CostFunction {
 public:
  explicit PriorCostFunction(std::shared_ptr<const internal::MarginalizationPriorData> data)
      : d_(std::move(data)) {
    set_num_residuals(static_cast<int>(d_->J.rows()));
    for (int a : d_->ambient_sizes) mutable_parameter_block_sizes()->push_back(a);
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const internal::MarginalizationPriorData& d = *d_;
    const int n = d.tangent_size;
    const int rows = static_cast<int>(d.J.rows());
    const int num_blocks = static_cast<int>(d.blocks.size());

    // dx = x [-] x_lin, block by block.
    Scratch dx_buffer(n);
    double* dx = dx_buffer.data();
    for (int k = 0; k < num_blocks; ++k) {
      const double* x = parameters[k];
      const double* x0 = d.x_lin.data() + d.ambient_offsets[k];
      double* out = dx + d.tangent_offsets[k];
      if (d.manifolds[k] != nullptr) {
        if (!d.manifolds[k]->Minus(x, x0, out)) return false;
      } else {
        for (int i = 0; i < d.ambient_sizes[k]; ++i) out[i] = x[i] - x0[i];
      }
    }
    Eigen::Map<Eigen::VectorXd> r(residuals, rows);
    r = d.r0;
    r.noalias() += d.J * Eigen::Map<const Eigen::VectorXd>(dx, n);

    if (jacobians == nullptr) return true;
    Scratch minus_jacobian_buffer(d.max_minus_jacobian_size);
    for (int k = 0; k < num_blocks; ++k) {
      if (jacobians[k] == nullptr) continue;
      const int a = d.ambient_sizes[k];
      const int t = d.tangent_sizes[k];
      Eigen::Map<RowMajorMatrix> jac(jacobians[k], rows, a);
      if (d.manifolds[k] == nullptr) {
        jac = d.J.middleCols(d.tangent_offsets[k], t);
      } else {
        // d(x [-] x_lin)/dx approximated by MinusJacobian(x) (see the header): makes the
        // tangent Jacobian seen through PlusJacobian(x) exactly the fixed J_k.
        double* mj = minus_jacobian_buffer.data();
        if (!d.manifolds[k]->MinusJacobian(parameters[k], mj)) return false;
        jac.noalias() = d.J.middleCols(d.tangent_offsets[k], t) * Eigen::Map<const RowMajorMatrix>(mj, t, a);
      }
    }
    return true;
  }

 private:
  std::shared_ptr<const internal::MarginalizationPriorData> d_;
};

double Threshold(const MarginalizationOptions& o, double lambda_max) {
  return std::max(o.eigenvalue_threshold, o.relative_eigenvalue_threshold * std::max(lambda_max, 0.0));
}

bool AllFinite(const double* v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// MarginalizationPrior

MarginalizationPrior::MarginalizationPrior(std::shared_ptr<const internal::MarginalizationPriorData> data)
    : data_(std::move(data)) {}

const std::vector<double*>& MarginalizationPrior::blocks() const { return data_->blocks; }
int MarginalizationPrior::tangent_size() const { return data_->tangent_size; }
int MarginalizationPrior::rank() const { return data_->rank; }
const Eigen::MatrixXd& MarginalizationPrior::information() const { return data_->information; }
const Eigen::VectorXd& MarginalizationPrior::gradient() const { return data_->gradient; }
const Eigen::VectorXd& MarginalizationPrior::linearization_point() const { return data_->x_lin; }

int MarginalizationPrior::TangentOffset(const double* block) const {
  const auto it = data_->tangent_offset_of.find(block);
  return it == data_->tangent_offset_of.end() ? -1 : it->second;
}

ceres::CostFunction* MarginalizationPrior::MakeCostFunction() const { return new PriorCostFunction(data_); }

// ---------------------------------------------------------------------------------------
// Marginalizer

Marginalizer::Marginalizer(const MarginalizationOptions& options) : options_(options) {}

void Marginalizer::AddParameterBlock(double* block, int ambient_size, const ceres::Manifold* manifold) {
  if (block == nullptr) throw std::invalid_argument("Marginalizer: null parameter block");
  if (ambient_size <= 0) throw std::invalid_argument("Marginalizer: non-positive block size");
  if (manifold != nullptr && manifold->AmbientSize() != ambient_size) {
    throw std::invalid_argument("Marginalizer: manifold ambient size " +
                                std::to_string(manifold->AmbientSize()) + " != block size " +
                                std::to_string(ambient_size));
  }
  const Block b{block, ambient_size, manifold != nullptr ? manifold->TangentSize() : ambient_size, manifold};
  const auto it = block_index_.find(block);
  if (it != block_index_.end()) {
    blocks_[static_cast<size_t>(it->second)] = b;
  } else {
    block_index_.emplace(block, static_cast<int>(blocks_.size()));
    blocks_.push_back(b);
  }
}

void Marginalizer::SetLinearizationPoint(const double* block, const double* value) {
  if (block == nullptr || value == nullptr)
    throw std::invalid_argument("Marginalizer: null linearisation point");
  if (block_index_.count(block) == 0)
    throw std::invalid_argument("Marginalizer: linearisation point for an undeclared block");
  linearization_points_[block] = value;
}

void Marginalizer::AddResidualBlock(const ceres::CostFunction* cost, const ceres::LossFunction* loss,
                                    const std::vector<double*>& blocks) {
  if (cost == nullptr) throw std::invalid_argument("Marginalizer: null cost function");
  residuals_.push_back(Residual{cost, loss, blocks});
}

std::shared_ptr<const MarginalizationPrior> Marginalizer::Marginalize(
    const std::vector<double*>& marginalize) const {
  const int num_blocks = static_cast<int>(blocks_.size());
  std::vector<char> is_marginalized(static_cast<size_t>(num_blocks), 0);
  std::vector<char> touched(static_cast<size_t>(num_blocks), 0);
  std::vector<int> marginalized_order;
  for (double* p : marginalize) {
    const auto it = block_index_.find(p);
    if (it == block_index_.end()) {
      throw std::invalid_argument("Marginalizer: block to marginalise was never declared");
    }
    if (!is_marginalized[static_cast<size_t>(it->second)]) {
      is_marginalized[static_cast<size_t>(it->second)] = 1;
      marginalized_order.push_back(it->second);
    }
  }

  // Validate the residuals and resolve their blocks once; size the scratch buffers.
  std::vector<int> residual_block_index;  // flattened, residual by residual
  residual_block_index.reserve(residuals_.size() * 3);
  int max_rows = 0, max_blocks = 0, max_ambient_jacobian = 0, max_tangent_cols = 0;
  for (const Residual& res : residuals_) {
    const std::vector<int32_t>& sizes = res.cost->parameter_block_sizes();
    if (sizes.size() != res.blocks.size()) {
      throw std::invalid_argument("Marginalizer: residual has " + std::to_string(res.blocks.size()) +
                                  " blocks, its cost function takes " + std::to_string(sizes.size()));
    }
    const int rows = res.cost->num_residuals();
    int ambient_jacobian = 0, tangent_cols = 0;
    const size_t first = residual_block_index.size();
    for (size_t j = 0; j < res.blocks.size(); ++j) {
      const auto it = block_index_.find(res.blocks[j]);
      if (it == block_index_.end()) {
        throw std::invalid_argument("Marginalizer: residual uses an undeclared block");
      }
      const Block& blk = blocks_[static_cast<size_t>(it->second)];
      if (sizes[j] != blk.ambient_size) {
        throw std::invalid_argument("Marginalizer: residual block size " + std::to_string(sizes[j]) +
                                    " != declared size " + std::to_string(blk.ambient_size));
      }
      for (size_t q = first; q < residual_block_index.size(); ++q) {
        if (residual_block_index[q] == it->second) {
          throw std::invalid_argument("Marginalizer: block repeated within one residual");
        }
      }
      residual_block_index.push_back(it->second);
      touched[static_cast<size_t>(it->second)] = 1;
      ambient_jacobian += rows * blk.ambient_size;
      tangent_cols += blk.tangent_size;
    }
    max_rows = std::max(max_rows, rows);
    max_blocks = std::max(max_blocks, static_cast<int>(res.blocks.size()));
    max_ambient_jacobian = std::max(max_ambient_jacobian, ambient_jacobian);
    max_tangent_cols = std::max(max_tangent_cols, tangent_cols);
  }

  // Ordering: marginalised blocks first (so H_mm is the top-left corner), then the kept
  // blocks in declaration order.
  std::vector<int> offset(static_cast<size_t>(num_blocks), -1);
  int m = 0;
  for (int i : marginalized_order) {
    if (!touched[static_cast<size_t>(i)]) continue;
    offset[static_cast<size_t>(i)] = m;
    m += blocks_[static_cast<size_t>(i)].tangent_size;
  }
  int n = m;
  std::vector<int> kept;
  for (int i = 0; i < num_blocks; ++i) {
    if (!touched[static_cast<size_t>(i)] || is_marginalized[static_cast<size_t>(i)]) continue;
    offset[static_cast<size_t>(i)] = n;
    n += blocks_[static_cast<size_t>(i)].tangent_size;
    kept.push_back(i);
  }

  // PlusJacobian of every touched manifold block, evaluated once.
  std::vector<int> plus_jacobian_offset(static_cast<size_t>(num_blocks), -1);
  std::vector<double> plus_jacobians;
  {
    size_t total = 0;
    for (int i = 0; i < num_blocks; ++i) {
      const Block& blk = blocks_[static_cast<size_t>(i)];
      if (touched[static_cast<size_t>(i)] && blk.manifold != nullptr) {
        total += static_cast<size_t>(blk.ambient_size * blk.tangent_size);
      }
    }
    plus_jacobians.resize(total);
    int at = 0;
    for (int i = 0; i < num_blocks; ++i) {
      const Block& blk = blocks_[static_cast<size_t>(i)];
      if (!touched[static_cast<size_t>(i)] || blk.manifold == nullptr) continue;
      plus_jacobian_offset[static_cast<size_t>(i)] = at;
      if (!blk.manifold->PlusJacobian(blk.data, plus_jacobians.data() + at)) {
        throw std::invalid_argument("Marginalizer: PlusJacobian failed");
      }
      at += blk.ambient_size * blk.tangent_size;
    }
  }

  // Linearise and accumulate H = J^T J (upper block triangle), b = J^T r.
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd r_buffer(max_rows);
  std::vector<double> ambient_jacobians(static_cast<size_t>(max_ambient_jacobian));
  std::vector<double*> jacobian_ptrs(static_cast<size_t>(max_blocks));
  std::vector<int> col_of(static_cast<size_t>(max_blocks));
  Eigen::MatrixXd Jt_buffer(max_rows, max_tangent_cols);
  Eigen::RowVectorXd rtJ_buffer(max_tangent_cols);

  size_t flat = 0;
  for (const Residual& res : residuals_) {
    const int rows = res.cost->num_residuals();
    const int nb = static_cast<int>(res.blocks.size());
    const int* idx = residual_block_index.data() + flat;
    flat += static_cast<size_t>(nb);

    int at = 0;
    for (int j = 0; j < nb; ++j) {
      jacobian_ptrs[static_cast<size_t>(j)] = ambient_jacobians.data() + at;
      at += rows * blocks_[static_cast<size_t>(idx[j])].ambient_size;
    }
    if (!res.cost->Evaluate(res.blocks.data(), r_buffer.data(), jacobian_ptrs.data())) {
      throw std::invalid_argument("Marginalizer: residual evaluation failed");
    }
    if (!AllFinite(r_buffer.data(), rows) || !AllFinite(ambient_jacobians.data(), at)) {
      throw std::invalid_argument("Marginalizer: residual evaluation returned non-finite values");
    }

    // Tangent Jacobian = ambient Jacobian * PlusJacobian, side by side in Jt.
    int cols = 0;
    for (int j = 0; j < nb; ++j) {
      const Block& blk = blocks_[static_cast<size_t>(idx[j])];
      const Eigen::Map<const RowMajorMatrix> A(jacobian_ptrs[static_cast<size_t>(j)], rows, blk.ambient_size);
      col_of[static_cast<size_t>(j)] = cols;
      if (blk.manifold != nullptr) {
        const Eigen::Map<const RowMajorMatrix> P(
            plus_jacobians.data() + plus_jacobian_offset[static_cast<size_t>(idx[j])], blk.ambient_size,
            blk.tangent_size);
        Jt_buffer.block(0, cols, rows, blk.tangent_size).noalias() = A * P;
      } else {
        Jt_buffer.block(0, cols, rows, blk.tangent_size) = A;
      }
      cols += blk.tangent_size;
    }
    auto Jt = Jt_buffer.topLeftCorner(rows, cols);
    auto r = r_buffer.head(rows);

    if (res.loss != nullptr) {
      // First-order robustification, as Ceres's Corrector (ceres/internal/corrector.cc):
      // Triggs et al. 2000 correction J' = sqrt(rho') (I - alpha r r^T / |r|^2) J,
      // r' = sqrt(rho') / (1 - alpha) r with 0.5 alpha^2 - alpha = rho''/rho' |r|^2, where
      // rho'' > 0; plain sqrt(rho') scaling where rho'' <= 0. Both give J'^T r' = rho' J^T r.
      const double sq_norm = r.squaredNorm();
      double rho[3];
      res.loss->Evaluate(sq_norm, rho);
      if (!std::isfinite(rho[1]) || !std::isfinite(rho[2])) {
        throw std::invalid_argument("Marginalizer: loss function returned non-finite values");
      }
      // rho' <= 0: the residual is fully rejected; it carries no information.
      if (!(rho[1] > 0.0)) continue;
      const double sqrt_rho1 = std::sqrt(rho[1]);
      if (sq_norm == 0.0 || rho[2] <= 0.0) {
        Jt *= sqrt_rho1;
        r *= sqrt_rho1;
      } else {
        const double alpha = 1.0 - std::sqrt(1.0 + 2.0 * sq_norm * rho[2] / rho[1]);
        auto rtJ = rtJ_buffer.head(cols);
        rtJ.noalias() = r.transpose() * Jt;
        Jt.noalias() -= (alpha / sq_norm) * r * rtJ;
        Jt *= sqrt_rho1;
        r *= sqrt_rho1 / (1.0 - alpha);
      }
    }

    for (int ja = 0; ja < nb; ++ja) {
      const int a = idx[ja];
      const int oa = offset[static_cast<size_t>(a)];
      const int ta = blocks_[static_cast<size_t>(a)].tangent_size;
      const auto Ja = Jt.middleCols(col_of[static_cast<size_t>(ja)], ta);
      b.segment(oa, ta).noalias() += Ja.transpose() * r;
      for (int jb = ja; jb < nb; ++jb) {
        const int bi = idx[jb];
        const int ob = offset[static_cast<size_t>(bi)];
        const int tb = blocks_[static_cast<size_t>(bi)].tangent_size;
        const auto Jb = Jt.middleCols(col_of[static_cast<size_t>(jb)], tb);
        // Fill only the upper block triangle of the global ordering; mirrored below.
        if (oa <= ob) {
          H.block(oa, ob, ta, tb).noalias() += Ja.transpose() * Jb;
        } else {
          H.block(ob, oa, tb, ta).noalias() += Jb.transpose() * Ja;
        }
      }
    }
  }
  // Mirror (also symmetrises the diagonal blocks' round-off by construction: only the upper
  // triangle is ever read below).
  for (int j = 0; j < n; ++j) {
    for (int i = j + 1; i < n; ++i) H(i, j) = H(j, i);
  }

  // Schur complement with a thresholded pseudo-inverse of H_mm: with
  // H_mm = V S V^T, W = V_k S_k^(-1/2) over the eigenvalues above threshold,
  //   H* = H_rr - (W^T H_mr)^T (W^T H_mr),  b* = b_r - (W^T H_mr)^T (W^T b_m),
  // symmetric by construction. Dropping tiny eigenvalues instead of inverting them keeps
  // directions of x_m that no residual constrains from injecting huge spurious information.
  const int nr = n - m;
  Eigen::MatrixXd H_star = H.bottomRightCorner(nr, nr);
  Eigen::VectorXd b_star = b.tail(nr);
  if (m > 0) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H.topLeftCorner(m, m));
    const Eigen::VectorXd& s = es.eigenvalues();  // ascending
    const double thr = Threshold(options_, s(m - 1));
    int k = 0;
    while (k < m && s(m - 1 - k) > thr) ++k;
    if (k > 0 && nr > 0) {
      Eigen::MatrixXd W = es.eigenvectors().rightCols(k);
      for (int c = 0; c < k; ++c) W.col(c) /= std::sqrt(s(m - k + c));
      const Eigen::MatrixXd A = W.transpose() * H.topRightCorner(m, nr);  // k x nr
      const Eigen::VectorXd a = W.transpose() * b.head(m);
      H_star.noalias() -= A.transpose() * A;
      b_star.noalias() -= A.transpose() * a;
    }
  }

  // Square root of H*: H* = V S V^T, J = S_k^(1/2) V_k^T, r0 = S_k^(-1/2) V_k^T b*, so that
  // J^T J = H* and J^T r0 = b* on the range of H* (VINS-Mono's linearized_jacobians).
  auto data = std::make_shared<internal::MarginalizationPriorData>();
  int rank = 0;
  Eigen::MatrixXd J;
  Eigen::VectorXd r0;
  if (nr > 0) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H_star);
    const Eigen::VectorXd& s = es.eigenvalues();
    const double thr = Threshold(options_, s(nr - 1));
    while (rank < nr && s(nr - 1 - rank) > thr) ++rank;
    if (rank > 0) {
      const auto V = es.eigenvectors().rightCols(rank);
      const Eigen::ArrayXd sqrt_s = s.tail(rank).array().sqrt();
      J = sqrt_s.matrix().asDiagonal() * V.transpose();
      r0 = (V.transpose() * b_star).array() / sqrt_s;
    }
  }
  if (rank == 0) {
    // Ceres needs at least one residual; an identically zero one carries no information.
    J = Eigen::MatrixXd::Zero(1, nr);
    r0 = Eigen::VectorXd::Zero(1);
  }
  data->rank = rank;
  data->information.noalias() = J.transpose() * J;
  data->J = std::move(J);
  data->r0 = std::move(r0);
  data->tangent_size = nr;

  int ambient_total = 0;
  for (int i : kept) ambient_total += blocks_[static_cast<size_t>(i)].ambient_size;
  data->x_lin.resize(ambient_total);
  int ambient_at = 0;
  for (int i : kept) {
    const Block& blk = blocks_[static_cast<size_t>(i)];
    const int to = offset[static_cast<size_t>(i)] - m;
    data->blocks.push_back(blk.data);
    data->ambient_sizes.push_back(blk.ambient_size);
    data->tangent_sizes.push_back(blk.tangent_size);
    data->ambient_offsets.push_back(ambient_at);
    data->tangent_offsets.push_back(to);
    data->manifolds.push_back(blk.manifold);
    data->tangent_offset_of.emplace(blk.data, to);
    const auto lp = linearization_points_.find(blk.data);
    if (lp != linearization_points_.end()) {
      // Shift the offset to the given point: r0 <- r0 - J_k (x_k [-] x_lin_k).
      Eigen::VectorXd d(blk.tangent_size);
      if (blk.manifold != nullptr) {
        if (!blk.manifold->Minus(blk.data, lp->second, d.data()))
          throw std::invalid_argument("Marginalizer: Minus failed at the linearisation point");
      } else {
        d = Eigen::Map<const Eigen::VectorXd>(blk.data, blk.ambient_size) -
            Eigen::Map<const Eigen::VectorXd>(lp->second, blk.ambient_size);
      }
      data->r0.noalias() -= data->J.middleCols(to, blk.tangent_size) * d;
      data->x_lin.segment(ambient_at, blk.ambient_size) =
          Eigen::Map<const Eigen::VectorXd>(lp->second, blk.ambient_size);
    } else {
      data->x_lin.segment(ambient_at, blk.ambient_size) =
          Eigen::Map<const Eigen::VectorXd>(blk.data, blk.ambient_size);
    }
    ambient_at += blk.ambient_size;
    if (blk.manifold != nullptr) {
      data->max_minus_jacobian_size =
          std::max(data->max_minus_jacobian_size, blk.ambient_size * blk.tangent_size);
    }
  }
  data->gradient.noalias() = data->J.transpose() * data->r0;
  return std::make_shared<const MarginalizationPrior>(std::move(data));
}

Eigen::MatrixXd InformationOnRows(const Eigen::MatrixXd& H, int start, int size) {
  const int n = static_cast<int>(H.rows());
  if (start < 0 || size < 0 || start + size > n || H.cols() != n)
    throw std::invalid_argument("InformationOnRows: rows outside the matrix");
  const Eigen::VectorXd d = H.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd Hs = d.asDiagonal() * H * d.asDiagonal();
  std::vector<int> others;
  for (int i = 0; i < n; ++i) {
    if (i < start || i >= start + size) others.push_back(i);
  }
  Eigen::MatrixXd S = Hs.block(start, start, size, size);
  if (!others.empty()) {
    const int m = static_cast<int>(others.size());
    Eigen::MatrixXd Hoo(m, m), Hbo(size, m);
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < m; ++j) Hoo(i, j) = Hs(others[i], others[j]);
      for (int j = 0; j < size; ++j) Hbo(j, i) = Hs(start + j, others[i]);
    }
    Hoo.diagonal().array() += 1e-10;
    S -= Hbo * Hoo.ldlt().solve(Hbo.transpose());
  }
  const Eigen::VectorXd unscale = d.segment(start, size).cwiseInverse();
  S = unscale.asDiagonal() * S * unscale.asDiagonal();
  return 0.5 * (S + S.transpose());
}

}  // namespace freedog
