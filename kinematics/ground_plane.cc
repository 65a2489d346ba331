#include "kinematics/ground_plane.h"

#include <cmath>

#include <Eigen/Eigenvalues>

namespace freedog {

GroundPlaneFitResult FitGroundPlane(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& up,
                                    double min_spread_m) {
  GroundPlaneFitResult result;
  const size_t n = points.size();
  if (n < 3) {
    result.message = "need >= 3 points, got " + std::to_string(n);
    return result;
  }
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : points) {
    if (!p.allFinite()) {
      result.message = "non-finite point";
      return result;
    }
    c += p;
  }
  c /= static_cast<double>(n);
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (const auto& p : points) S += (p - c) * (p - c).transpose();
  S /= static_cast<double>(n);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(S);  // ascending eigenvalues
  // The middle eigenvalue measures the second in-plane direction: zero for collinear points.
  if (std::sqrt(std::max(0.0, eig.eigenvalues()(1))) < min_spread_m) {
    result.message = "points are (nearly) collinear: the plane is undetermined";
    return result;
  }
  Eigen::Vector3d normal = eig.eigenvectors().col(0).normalized();
  if (normal.dot(up) < 0.0) normal = -normal;
  result.plane.normal = normal;
  result.plane.offset = normal.dot(c);
  result.rms_error_m = std::sqrt(std::max(0.0, eig.eigenvalues()(0)));
  result.ok = true;
  return result;
}

}  // namespace freedog
