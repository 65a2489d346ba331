#include "kinematics/rigid_registration.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/SVD>

namespace freedog {
namespace {

// RMS distance of the points from their best-fit line through the centroid (the square root
// of the two smallest eigenvalues' sum of the scatter / n): zero for collinear points.
double SpreadAboutLine(const std::vector<Eigen::Vector3d>& p, const std::vector<double>& w, double total) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < p.size(); ++i) c += w[i] * p[i];
  c /= total;
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < p.size(); ++i) S += w[i] * (p[i] - c) * (p[i] - c).transpose();
  S /= total;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(S);
  return std::sqrt(std::max(0.0, eig.eigenvalues()(0) + eig.eigenvalues()(1)));
}

bool AllFinite(const std::vector<Eigen::Vector3d>& p) {
  for (const auto& v : p) {
    if (!v.allFinite()) return false;
  }
  return true;
}

double WeightedRms(const std::vector<Eigen::Vector3d>& p_b, const std::vector<Eigen::Vector3d>& p_a,
                   const std::vector<double>& w, double total, const Rigid3d& T_a_b) {
  double sum = 0.0;
  for (size_t i = 0; i < p_b.size(); ++i) sum += w[i] * (p_a[i] - T_a_b * p_b[i]).squaredNorm();
  return std::sqrt(sum / total);
}

}  // namespace

bool RigidRegistrationOptions::IsValid(std::string* error) const {
  if (!(min_spread_m >= 0.0) || !std::isfinite(min_spread_m)) {
    if (error) *error = "min_spread_m must be finite and >= 0";
    return false;
  }
  return true;
}

RigidRegistrationResult RegisterThreePoints(const Eigen::Vector3d p_b[3], const Eigen::Vector3d p_a[3],
                                            const RigidRegistrationOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("RegisterThreePoints: " + error);
  RigidRegistrationResult result;
  const std::vector<Eigen::Vector3d> b(p_b, p_b + 3), a(p_a, p_a + 3);
  const std::vector<double> w(3, 1.0);
  if (!AllFinite(a) || !AllFinite(b)) {
    result.message = "non-finite point";
    return result;
  }
  if (SpreadAboutLine(b, w, 3.0) < options.min_spread_m ||
      SpreadAboutLine(a, w, 3.0) < options.min_spread_m) {
    result.message = "the three points are (nearly) collinear";
    return result;
  }
  // Triad of each triangle: e1 along the first edge, e3 normal to the triangle, e2 = e3 x e1.
  // The same construction applied to both sets gives F_a = R F_b, hence R = F_a F_b^T; the
  // translation then maps the centroids onto each other.
  auto triad = [](const Eigen::Vector3d p[3]) {
    const Eigen::Vector3d e1 = (p[1] - p[0]).normalized();
    const Eigen::Vector3d e3 = e1.cross(p[2] - p[0]).normalized();
    Eigen::Matrix3d F;
    F.col(0) = e1;
    F.col(1) = e3.cross(e1);
    F.col(2) = e3;
    return F;
  };
  const Eigen::Matrix3d R_a_b = triad(p_a) * triad(p_b).transpose();
  const Eigen::Vector3d c_a = (p_a[0] + p_a[1] + p_a[2]) / 3.0;
  const Eigen::Vector3d c_b = (p_b[0] + p_b[1] + p_b[2]) / 3.0;
  result.T_a_b = Rigid3d(Eigen::Quaterniond(R_a_b).normalized(), Eigen::Vector3d(c_a - R_a_b * c_b));
  result.rms_error_m = WeightedRms(b, a, w, 3.0, result.T_a_b);
  result.ok = true;
  return result;
}

RigidRegistrationResult RegisterPointsLeastSquares(const std::vector<Eigen::Vector3d>& p_b,
                                                   const std::vector<Eigen::Vector3d>& p_a,
                                                   const std::vector<double>& weights,
                                                   const RigidRegistrationOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("RegisterPointsLeastSquares: " + error);
  if (p_a.size() != p_b.size()) {
    throw std::invalid_argument("RegisterPointsLeastSquares: " + std::to_string(p_b.size()) +
                                " points in b, " + std::to_string(p_a.size()) + " in a");
  }
  if (!weights.empty() && weights.size() != p_b.size()) {
    throw std::invalid_argument("RegisterPointsLeastSquares: " + std::to_string(weights.size()) +
                                " weights for " + std::to_string(p_b.size()) + " points");
  }
  RigidRegistrationResult result;
  const size_t n = p_b.size();
  if (n < 3) {
    result.message = "need >= 3 correspondences, got " + std::to_string(n);
    return result;
  }
  if (!AllFinite(p_a) || !AllFinite(p_b)) {
    result.message = "non-finite point";
    return result;
  }
  std::vector<double> w = weights.empty() ? std::vector<double>(n, 1.0) : weights;
  double total = 0.0;
  for (double wi : w) {
    if (!(wi >= 0.0) || !std::isfinite(wi)) {
      result.message = "weights must be finite and >= 0";
      return result;
    }
    total += wi;
  }
  if (!(total > 0.0)) {
    result.message = "total weight is zero";
    return result;
  }
  if (SpreadAboutLine(p_b, w, total) < options.min_spread_m ||
      SpreadAboutLine(p_a, w, total) < options.min_spread_m) {
    result.message = "the points are (nearly) collinear";
    return result;
  }
  Eigen::Vector3d c_a = Eigen::Vector3d::Zero(), c_b = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    c_a += w[i] * p_a[i];
    c_b += w[i] * p_b[i];
  }
  c_a /= total;
  c_b /= total;
  // Cross-covariance H = sum w (p_b - c_b)(p_a - c_a)^T; with H = U S V^T the rotation that
  // maximises trace(R H) is R = V D U^T, D = diag(1, 1, det(V U^T)) (Umeyama eq. 39-40).
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < n; ++i) H += w[i] * (p_b[i] - c_b) * (p_a[i] - c_a).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0) D(2, 2) = -1.0;
  const Eigen::Matrix3d R_a_b = svd.matrixV() * D * svd.matrixU().transpose();
  result.T_a_b = Rigid3d(Eigen::Quaterniond(R_a_b).normalized(), Eigen::Vector3d(c_a - R_a_b * c_b));
  result.rms_error_m = WeightedRms(p_b, p_a, w, total, result.T_a_b);
  result.ok = true;
  return result;
}

}  // namespace freedog
