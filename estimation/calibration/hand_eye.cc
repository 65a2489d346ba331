#include "estimation/calibration/hand_eye.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include <ceres/ceres.h>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "kinematics/rotation.h"

namespace freedog {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string Fmt(const char* fmt, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer), fmt, a, b, c, d);
  return buffer;
}

// Unit quaternion with a rotation-vector tangent applied on the left, q ⊞ δ = Exp(δ) q, so
// that the covariance of δ is the rotation's covariance in radians in the frame the rotation
// maps into. (Ceres's own quaternion manifolds use the half angle, q_δ = [cos|δ|, sin|δ| δ/|δ|],
// whose tangent covariance would be a quarter of the rotation's.)
struct LeftRotationVectorPlus {
  template <typename T>
  bool Plus(const T* x, const T* delta, T* x_plus_delta) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(x);
    const Vector3<T> d(delta[0], delta[1], delta[2]);
    Eigen::Map<Eigen::Quaternion<T>> out(x_plus_delta);
    out = QuaternionExp<T>(d) * q;
    return true;
  }
  template <typename T>
  bool Minus(const T* y, const T* x, T* y_minus_x) const {
    const Eigen::Map<const Eigen::Quaternion<T>> qy(y), qx(x);
    const Vector3<T> d = QuaternionLog<T>(Eigen::Quaternion<T>(qy * qx.conjugate()));
    for (int i = 0; i < 3; ++i) y_minus_x[i] = d(i);
    return true;
  }
};

// One stop's residual, HandEyeResidual's two forms.
struct AXZBStopResidual {
  AXZBStopResidual(const Rigid3d& A, const Rigid3d& B, const Eigen::Matrix<double, 6, 6>& sqrt_information,
                   HandEyeResidual form)
      : A_(A), B_(B), sqrt_information_(sqrt_information), form_(form) {}

  template <typename T>
  bool operator()(const T* qx, const T* tx, const T* qz, const T* tz, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q_X(qx), q_Z(qz);
    const Eigen::Map<const Vector3<T>> t_X(tx), t_Z(tz);
    const Eigen::Quaternion<T> q_A = A_.q.cast<T>(), q_B = B_.q.cast<T>();
    const Vector3<T> t_A = A_.t.cast<T>(), t_B = B_.t.cast<T>();
    Vector3<T> dt;
    Eigen::Quaternion<T> dq;
    if (form_ == HandEyeResidual::kPredictA) {
      // P = Z B X⁻¹; X⁻¹ = (q_X*, −q_X* t_X).
      const Eigen::Quaternion<T> q_Xi = q_X.conjugate();
      const Eigen::Quaternion<T> q_P = q_Z * q_B * q_Xi;
      const Vector3<T> t_P = q_Z * (q_B * Vector3<T>(-(q_Xi * t_X)) + t_B) + t_Z;
      dt = t_A - t_P;
      dq = q_P.conjugate() * q_A;
    } else {
      dt = (q_A * t_X + t_A) - (q_Z * t_B + t_Z);
      dq = (q_Z * q_B).conjugate() * (q_A * q_X);
    }
    Eigen::Matrix<T, 6, 1> r;
    r << dt, QuaternionLog<T>(dq);
    Eigen::Map<Eigen::Matrix<T, 6, 1>> out(residual);
    out = sqrt_information_.cast<T>() * r;
    return true;
  }

  Rigid3d A_, B_;
  Eigen::Matrix<double, 6, 6> sqrt_information_;
  HandEyeResidual form_;
};

Eigen::Matrix3d ProjectToSO3(const Eigen::Matrix3d& M) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

bool IsFinite(const Rigid3d& T) { return T.q.coeffs().allFinite() && T.t.allFinite(); }

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t n = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + n, v.end());
  const double upper = v[n];
  if (v.size() % 2 == 1) return upper;
  return 0.5 * (upper + *std::max_element(v.begin(), v.begin() + n));
}

std::string AxisText(const Eigen::Vector3d& a) { return Fmt("[%.3f, %.3f, %.3f]", a.x(), a.y(), a.z()); }

// Normalised copies (files and Jets may carry slightly non-unit quaternions).
std::vector<Rigid3d> Normalized(const std::vector<Rigid3d>& poses) {
  std::vector<Rigid3d> out = poses;
  for (Rigid3d& T : out) T.Normalize();
  return out;
}

// Covariance of T⁻¹ from that of T, both as [δφ; δt] with T = (Exp(δφ) R̂, t̂ + δt):
// T⁻¹ = (R̂ᵀ Exp(−δφ), −R̂ᵀ Exp(−δφ)(t̂ + δt)), so δφ' = −R̂ᵀ δφ, δt' = −R̂ᵀ [t̂]× δφ − R̂ᵀ δt.
Eigen::Matrix<double, 6, 6> InverseCovariance(const Rigid3d& T, const Eigen::Matrix<double, 6, 6>& C) {
  const Eigen::Matrix3d Rt = T.Rotation().transpose();
  Eigen::Matrix<double, 6, 6> J = Eigen::Matrix<double, 6, 6>::Zero();
  J.topLeftCorner<3, 3>() = -Rt;
  J.bottomLeftCorner<3, 3>() = -Rt * Hat<double>(T.t);
  J.bottomRightCorner<3, 3>() = -Rt;
  return J * C * J.transpose();
}

TransformSigma SigmaOf(const Eigen::Matrix<double, 6, 6>& C) {
  TransformSigma s;
  const Eigen::Matrix<double, 6, 1> d = C.diagonal().cwiseMax(0.0).cwiseSqrt();
  s.rotation = d.head<3>();
  s.translation = d.tail<3>();
  return s;
}

// The Ceres refinement of A_i X = Z B_i from (result->X, result->Z); fills X, Z, their
// covariances and σ, the iteration count and the variance factor (not the residual stats).
void Refine(const std::vector<Rigid3d>& A, const std::vector<Rigid3d>& B, const HandEyeOptions& options,
            bool body_is_inverse, HandEyeResult* result) {
  if (!options.refine) return;
  Eigen::Quaterniond q_X = result->X.q, q_Z = result->Z.q;
  Eigen::Vector3d t_X = result->X.t, t_Z = result->Z.t;
  std::unique_ptr<ceres::Problem> problem;
  ceres::Solver::Summary summary;
  for (int pass = 0; pass < options.weighting_passes; ++pass) {
    const Rigid3d X(q_X.normalized(), t_X), Z(q_Z.normalized(), t_Z);
    problem = std::make_unique<ceres::Problem>();
    for (size_t i = 0; i < A.size(); ++i) {
      const Eigen::Matrix<double, 6, 6> covariance =
          AXZBStopCovariance(A[i], B[i], X, Z, options, body_is_inverse);
      const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(covariance);
      if (llt.info() != Eigen::Success)
        throw HandEyeError("stop " + std::to_string(i) + ": residual covariance is not positive definite");
      const Eigen::Matrix<double, 6, 6> sqrt_information =
          llt.matrixL().solve(Eigen::Matrix<double, 6, 6>::Identity());
      ceres::LossFunction* loss =
          options.huber_scale > 0.0 ? new ceres::HuberLoss(options.huber_scale) : nullptr;
      problem->AddResidualBlock(MakeAXZBStopCost(A[i], B[i], sqrt_information, options.residual), loss,
                                q_X.coeffs().data(), t_X.data(), q_Z.coeffs().data(), t_Z.data());
    }
    problem->SetManifold(q_X.coeffs().data(), NewHandEyeRotationManifold());
    problem->SetManifold(q_Z.coeffs().data(), NewHandEyeRotationManifold());
    ceres::Solver::Options solver;
    solver.linear_solver_type = ceres::DENSE_QR;
    solver.max_num_iterations = options.max_iterations;
    solver.function_tolerance = 1e-14;
    solver.gradient_tolerance = 1e-14;
    solver.parameter_tolerance = 1e-14;
    solver.logging_type = ceres::SILENT;
    solver.minimizer_progress_to_stdout = false;
    solver.num_threads = 1;
    ceres::Solve(solver, problem.get(), &summary);
    if (!summary.IsSolutionUsable()) {
      throw HandEyeError("hand-eye refinement failed: " + summary.message);
    }
  }
  result->iterations = static_cast<int>(summary.iterations.size());
  result->X = Rigid3d(q_X.normalized(), t_X);
  result->Z = Rigid3d(q_Z.normalized(), t_Z);

  // Covariance: the inverse of the Gauss–Newton information JᵀJ at the solution, in the
  // manifold's tangent spaces; with scale_covariance multiplied by σ0² = 2 F / (m − n), F the
  // final cost (½ Σ ρ(‖r‖²)), m = 6 N residuals, n = 12 parameters.
  const int dof = 6 * static_cast<int>(A.size()) - 12;
  result->variance_factor = options.scale_covariance && dof > 0 ? 2.0 * summary.final_cost / dof : 1.0;
  ceres::Covariance::Options cov_options;
  cov_options.algorithm_type = ceres::DENSE_SVD;
  cov_options.null_space_rank = -1;  // rank-deficient: report failure, not a pseudo-inverse
  ceres::Covariance covariance(cov_options);
  const double* blocks[4] = {q_X.coeffs().data(), t_X.data(), q_Z.coeffs().data(), t_Z.data()};
  std::vector<std::pair<const double*, const double*>> pairs;
  for (int k = 0; k < 2; ++k) {
    pairs.emplace_back(blocks[2 * k], blocks[2 * k]);
    pairs.emplace_back(blocks[2 * k], blocks[2 * k + 1]);
    pairs.emplace_back(blocks[2 * k + 1], blocks[2 * k + 1]);
  }
  result->covariance_ok = covariance.Compute(pairs, problem.get());
  if (!result->covariance_ok) return;
  Eigen::Matrix<double, 6, 6>* out[2] = {&result->X_covariance, &result->Z_covariance};
  for (int k = 0; k < 2; ++k) {
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> rr, rt, tt;
    covariance.GetCovarianceBlockInTangentSpace(blocks[2 * k], blocks[2 * k], rr.data());
    covariance.GetCovarianceBlockInTangentSpace(blocks[2 * k], blocks[2 * k + 1], rt.data());
    covariance.GetCovarianceBlockInTangentSpace(blocks[2 * k + 1], blocks[2 * k + 1], tt.data());
    Eigen::Matrix<double, 6, 6>& C = *out[k];
    C.topLeftCorner<3, 3>() = rr;
    C.topRightCorner<3, 3>() = rt;
    C.bottomLeftCorner<3, 3>() = rt.transpose();
    C.bottomRightCorner<3, 3>() = tt;
    C *= result->variance_factor;
  }
  result->X_sigma = SigmaOf(result->X_covariance);
  result->Z_sigma = SigmaOf(result->Z_covariance);
}

}  // namespace

bool HandEyeOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& text) {
    if (error) *error = "HandEyeOptions." + text;
    return false;
  };
  if (!(camera_rotation_sigma_rad > 0.0) || !std::isfinite(camera_rotation_sigma_rad))
    return fail("camera_rotation_sigma_rad must be positive");
  if (!(camera_translation_sigma_m > 0.0) || !std::isfinite(camera_translation_sigma_m))
    return fail("camera_translation_sigma_m must be positive");
  if (!(body_rotation_sigma_rad >= 0.0) || !std::isfinite(body_rotation_sigma_rad))
    return fail("body_rotation_sigma_rad must be non-negative");
  if (!(body_translation_sigma_m >= 0.0) || !std::isfinite(body_translation_sigma_m))
    return fail("body_translation_sigma_m must be non-negative");
  if (weighting_passes < 1) return fail("weighting_passes must be at least 1");
  if (!(huber_scale >= 0.0)) return fail("huber_scale must be 0 (off) or positive");
  if (!(min_axis_spread_rad >= 0.0) || min_axis_spread_rad > kPi / 2)
    return fail("min_axis_spread_rad must be in [0, pi/2]");
  if (!(min_relative_rotation_rad >= 0.0)) return fail("min_relative_rotation_rad must be non-negative");
  if (min_stops < 3) return fail("min_stops must be at least 3 (two independent relative motions)");
  if (max_iterations < 1) return fail("max_iterations must be at least 1");
  return true;
}

ceres::CostFunction* MakeAXZBStopCost(const Rigid3d& A, const Rigid3d& B,
                                      const Eigen::Matrix<double, 6, 6>& sqrt_information,
                                      HandEyeResidual residual) {
  return new ceres::AutoDiffCostFunction<AXZBStopResidual, 6, 4, 3, 4, 3>(
      new AXZBStopResidual(A, B, sqrt_information, residual));
}

Eigen::Matrix<double, 6, 6> AXZBStopCovariance(const Rigid3d& A, const Rigid3d& B, const Rigid3d& X,
                                               const Rigid3d& Z, const HandEyeOptions& options,
                                               bool body_is_inverse) {
  const Eigen::Matrix<double, 6, 6> I = Eigen::Matrix<double, 6, 6>::Identity();
  auto residual = [&](const Rigid3d& a, const Rigid3d& b) {
    const AXZBStopResidual f(a, b, I, options.residual);
    Eigen::Matrix<double, 6, 1> r;
    f(X.q.coeffs().data(), X.t.data(), Z.q.coeffs().data(), Z.t.data(), r.data());
    return r;
  };
  // δ = [δφ; δt] applied as (Exp(δφ) R, t + δt).
  auto perturb = [](const Rigid3d& T, const Eigen::Matrix<double, 6, 1>& d) {
    return Rigid3d((QuaternionExp<double>(Eigen::Vector3d(d.head<3>())) * T.q).normalized(),
                   Eigen::Vector3d(T.t + d.tail<3>()));
  };
  const Rigid3d B_given = body_is_inverse ? B.Inverse() : B;
  const double h = 1e-6;
  Eigen::Matrix<double, 6, 6> JA, JB;
  for (int k = 0; k < 6; ++k) {
    Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
    d(k) = h;
    JA.col(k) = (residual(perturb(A, d), B) - residual(perturb(A, -d), B)) / (2 * h);
    const Rigid3d Bp = perturb(B_given, d), Bm = perturb(B_given, -d);
    JB.col(k) = (residual(A, body_is_inverse ? Bp.Inverse() : Bp) -
                 residual(A, body_is_inverse ? Bm.Inverse() : Bm)) /
                (2 * h);
  }
  Eigen::Matrix<double, 6, 1> sa, sb;
  sa << Eigen::Vector3d::Constant(options.camera_rotation_sigma_rad),
      Eigen::Vector3d::Constant(options.camera_translation_sigma_m);
  sb << Eigen::Vector3d::Constant(options.body_rotation_sigma_rad),
      Eigen::Vector3d::Constant(options.body_translation_sigma_m);
  const Eigen::Matrix<double, 6, 6> C =
      JA * sa.cwiseAbs2().asDiagonal() * JA.transpose() + JB * sb.cwiseAbs2().asDiagonal() * JB.transpose();
  return 0.5 * (C + C.transpose());
}

ceres::Manifold* NewHandEyeRotationManifold() {
  return new ceres::AutoDiffManifold<LeftRotationVectorPlus, 4, 3>;
}

HandEyeResidualStats AXZBResiduals(const std::vector<Rigid3d>& A, const std::vector<Rigid3d>& B,
                                   const Rigid3d& X, const Rigid3d& Z) {
  std::vector<double> t, r;
  for (size_t i = 0; i < A.size() && i < B.size(); ++i) {
    const Rigid3d AX = A[i] * X, ZB = Z * B[i];
    t.push_back((AX.t - ZB.t).norm());
    r.push_back(QuaternionLog<double>(ZB.q.conjugate() * AX.q).norm());
  }
  HandEyeResidualStats s;
  if (t.empty()) return s;
  s.translation_median_m = Median(t);
  s.rotation_median_rad = Median(r);
  s.translation_max_m = *std::max_element(t.begin(), t.end());
  s.rotation_max_rad = *std::max_element(r.begin(), r.end());
  return s;
}

void CheckHandEyeObservability(const std::vector<Rigid3d>& A, const std::vector<Rigid3d>& B,
                               const HandEyeOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw HandEyeError(error);
  if (A.size() != B.size()) {
    throw HandEyeError("mismatched pose counts: " + std::to_string(A.size()) + " body/robot poses but " +
                       std::to_string(B.size()) + " camera poses; every stop needs one of each");
  }
  if (static_cast<int>(A.size()) < options.min_stops) {
    throw HandEyeError(std::to_string(A.size()) + " stops: at least " + std::to_string(options.min_stops) +
                       " are needed, since the camera's rotation relative to the body is fixed only by two "
                       "relative motions about different axes");
  }
  for (size_t i = 0; i < A.size(); ++i) {
    if (!IsFinite(A[i]) || !IsFinite(B[i]) || A[i].q.norm() < 0.5 || B[i].q.norm() < 0.5) {
      throw HandEyeError("stop " + std::to_string(i) + ": pose is not finite or its quaternion is not unit");
    }
  }
  // Relative motions A_i⁻¹ A_j (X's AX = XB, hand_eye.h): their rotation axes, weighted by
  // angle. With all axes parallel to one u, a rotation of X about u (and a shift of it along
  // u) leaves every A_ij X = X B_ij satisfied.
  const std::vector<Rigid3d> An = Normalized(A);
  std::vector<Eigen::Vector3d> axes;
  double largest = 0.0;
  for (size_t i = 0; i < An.size(); ++i) {
    for (size_t j = i + 1; j < An.size(); ++j) {
      const Eigen::Vector3d w = QuaternionLog<double>(An[i].q.conjugate() * An[j].q);
      const double angle = w.norm();
      largest = std::max(largest, angle);
      if (angle > options.min_relative_rotation_rad && angle < kPi - options.min_relative_rotation_rad) {
        axes.push_back(w / angle);
      }
    }
  }
  if (axes.empty()) {
    throw HandEyeError(
        Fmt("the orientation is the same at every stop (largest rotation between stops %.3g "
            "rad): the camera's rotation relative to the body cannot be determined; rotate "
            "the body between stops",
            largest));
  }
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& a : axes) S += a * a.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(S);
  const Eigen::Vector3d u = eig.eigenvectors().col(2);  // dominant axis
  double spread = 0.0;
  for (const Eigen::Vector3d& a : axes)
    spread = std::max(spread, std::acos(std::min(1.0, std::abs(a.dot(u)))));
  if (spread < options.min_axis_spread_rad) {
    throw HandEyeError(Fmt("every rotation between stops is about nearly the same axis (all within %.2f deg "
                           "of ",
                           spread * 180.0 / kPi) +
                       AxisText(u) +
                       "): the camera's rotation relative to the body about that axis and its offset "
                       "along it cannot be determined; add motions about a second axis (at least " +
                       Fmt("%.1f deg apart)", options.min_axis_spread_rad * 180.0 / kPi));
  }
}

Rigid3d SolveAXXBParkMartin(const std::vector<Rigid3d>& A, const std::vector<Rigid3d>& B,
                            double min_rotation_rad) {
  if (A.size() != B.size() || A.empty()) throw HandEyeError("SolveAXXBParkMartin: mismatched or empty input");
  // Near π a rotation vector's sign is decided by noise, and a pair whose α and β flipped
  // independently would pull R_X away; such motions are left to the refinement, unless
  // nothing else is left.
  const double max_rotation = kPi - 0.2;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  int used = 0;
  for (int pass = 0; pass < 2 && used < 2; ++pass) {
    H.setZero();
    used = 0;
    for (size_t k = 0; k < A.size(); ++k) {
      const Eigen::Vector3d alpha = QuaternionLog<double>(A[k].q.normalized());
      const Eigen::Vector3d beta = QuaternionLog<double>(B[k].q.normalized());
      if (alpha.norm() < min_rotation_rad) continue;
      if (pass == 0 && alpha.norm() > max_rotation) continue;
      H += beta * alpha.transpose();
      ++used;
    }
  }
  // R_X β_k = α_k in least squares: R_X = V diag(1, 1, det) Uᵀ for H = Σ β αᵀ = U S Vᵀ.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  const Eigen::Matrix3d R_X = svd.matrixV() * D * svd.matrixU().transpose();
  Eigen::MatrixXd C(3 * A.size(), 3);
  Eigen::VectorXd d(3 * A.size());
  for (size_t k = 0; k < A.size(); ++k) {
    C.block<3, 3>(3 * k, 0) = A[k].q.normalized().toRotationMatrix() - Eigen::Matrix3d::Identity();
    d.segment<3>(3 * k) = R_X * B[k].t - A[k].t;
  }
  const Eigen::Vector3d t_X = C.colPivHouseholderQr().solve(d);
  return Rigid3d(Eigen::Quaterniond(R_X), t_X);
}

void SolveAXZBShah(const std::vector<Rigid3d>& A, const std::vector<Rigid3d>& B, Rigid3d* X, Rigid3d* Z) {
  if (A.size() != B.size() || A.empty()) throw HandEyeError("SolveAXZBShah: mismatched or empty input");
  // R_A R_X = R_Z R_B  ⇔  (I ⊗ R_A) vec(R_X) − (R_Bᵀ ⊗ I) vec(R_Z) = 0 (column-major vec).
  // The normal matrix Σ KᵀK is 18 × 18 whatever the number of stops.
  Eigen::Matrix<double, 18, 18> N = Eigen::Matrix<double, 18, 18>::Zero();
  for (size_t i = 0; i < A.size(); ++i) {
    const Eigen::Matrix3d RA = A[i].q.normalized().toRotationMatrix();
    const Eigen::Matrix3d RB = B[i].q.normalized().toRotationMatrix();
    Eigen::Matrix<double, 9, 18> K = Eigen::Matrix<double, 9, 18>::Zero();
    for (int b = 0; b < 3; ++b) K.block<3, 3>(3 * b, 3 * b) = RA;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) K.block<3, 3>(3 * r, 9 + 3 * c) = -RB(c, r) * Eigen::Matrix3d::Identity();
    }
    N += K.transpose() * K;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 18, 18>> eig(N);
  const Eigen::Matrix<double, 18, 1> v = eig.eigenvectors().col(0);
  Eigen::Matrix3d RX = Eigen::Map<const Eigen::Matrix3d>(v.data());
  Eigen::Matrix3d RZ = Eigen::Map<const Eigen::Matrix3d>(v.data() + 9);
  // The null vector has an arbitrary scale and sign; det(R_X) = 1 fixes both.
  const double det = RX.determinant();
  const double scale = (det < 0 ? -1.0 : 1.0) / std::cbrt(std::abs(det) > 1e-300 ? std::abs(det) : 1.0);
  RX = ProjectToSO3(scale * RX);
  RZ = ProjectToSO3(scale * RZ);
  // R_A t_X + t_A = R_Z t_B + t_Z  ⇔  [R_A, −I] [t_X; t_Z] = R_Z t_B − t_A.
  Eigen::MatrixXd C(3 * A.size(), 6);
  Eigen::VectorXd d(3 * A.size());
  for (size_t i = 0; i < A.size(); ++i) {
    C.block<3, 3>(3 * i, 0) = A[i].q.normalized().toRotationMatrix();
    C.block<3, 3>(3 * i, 3) = -Eigen::Matrix3d::Identity();
    d.segment<3>(3 * i) = RZ * B[i].t - A[i].t;
  }
  const Eigen::Matrix<double, 6, 1> t = C.colPivHouseholderQr().solve(d);
  *X = Rigid3d(Eigen::Quaterniond(RX), Eigen::Vector3d(t.head<3>()));
  *Z = Rigid3d(Eigen::Quaterniond(RZ), Eigen::Vector3d(t.tail<3>()));
}

HandEyeResult CalibrateHandEyeAXXB(const std::vector<Rigid3d>& T_w_b_in, const std::vector<Rigid3d>& T_c_t_in,
                                   const HandEyeOptions& options) {
  CheckHandEyeObservability(T_w_b_in, T_c_t_in, options);
  const std::vector<Rigid3d> T_w_b = Normalized(T_w_b_in), T_c_t = Normalized(T_c_t_in);
  // Park & Martin on every pair of stops: A_ij = T_b_i_b_j (body motion), B_ij = T_c_i_c_j
  // (camera motion), A_ij X = X B_ij.
  std::vector<Rigid3d> A_rel, B_rel;
  for (size_t i = 0; i < T_w_b.size(); ++i) {
    for (size_t j = i + 1; j < T_w_b.size(); ++j) {
      A_rel.push_back(T_w_b[i].Inverse() * T_w_b[j]);
      B_rel.push_back(T_c_t[i] * T_c_t[j].Inverse());
    }
  }
  HandEyeResult result;
  result.num_stops = static_cast<int>(T_w_b.size());
  result.X_initial = SolveAXXBParkMartin(A_rel, B_rel, options.min_relative_rotation_rad);
  std::vector<Rigid3d> targets;
  for (size_t i = 0; i < T_w_b.size(); ++i) targets.push_back(T_w_b[i] * result.X_initial * T_c_t[i]);
  result.Z_initial = AverageRigid(targets);
  // Refine as A_i X' = Z' B_i with A_i = T_c_t, B_i = T_b_w, X' = T_t_w, Z' = T_c_b.
  std::vector<Rigid3d> B;
  for (const Rigid3d& T : T_w_b) B.push_back(T.Inverse());
  HandEyeResult inner;
  inner.X = result.Z_initial.Inverse();
  inner.Z = result.X_initial.Inverse();
  Refine(T_c_t, B, options, /*body_is_inverse=*/true, &inner);
  result.X = inner.Z.Inverse();
  result.Z = inner.X.Inverse();
  result.iterations = inner.iterations;
  result.variance_factor = inner.variance_factor;
  result.covariance_ok = inner.covariance_ok;
  if (inner.covariance_ok) {
    result.X_covariance = InverseCovariance(inner.Z, inner.Z_covariance);
    result.Z_covariance = InverseCovariance(inner.X, inner.X_covariance);
    result.X_sigma = SigmaOf(result.X_covariance);
    result.Z_sigma = SigmaOf(result.Z_covariance);
  }
  std::vector<Rigid3d> T_t_c;
  for (const Rigid3d& T : T_c_t) T_t_c.push_back(T.Inverse());
  result.residuals = AXZBResiduals(T_w_b, T_t_c, result.X, result.Z);
  return result;
}

HandEyeResult CalibrateHandEyeAXZB(const std::vector<Rigid3d>& A_in, const std::vector<Rigid3d>& B_in,
                                   const HandEyeOptions& options) {
  CheckHandEyeObservability(A_in, B_in, options);
  const std::vector<Rigid3d> A = Normalized(A_in), B = Normalized(B_in);
  HandEyeResult result;
  result.num_stops = static_cast<int>(A.size());
  SolveAXZBShah(A, B, &result.X, &result.Z);
  result.X_initial = result.X;
  result.Z_initial = result.Z;
  Refine(A, B, options, /*body_is_inverse=*/false, &result);
  result.residuals = AXZBResiduals(A, B, result.X, result.Z);
  return result;
}

}  // namespace freedog
