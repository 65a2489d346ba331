// Rigid transform between two point sets from correspondences: find T_a_b such that
// p_a_i ~= T_a_b * p_b_i. §4.1 solves the body pose this way from stance-foot positions
// (p_b_i by forward kinematics, p_a_i = the stored world positions): "uniquely determined
// for exactly three feet on the ground and overconstrained for four".
//
// Two solvers:
//  * RegisterThreePoints: the closed form by vector geometry the thesis mentions for three
//    correspondences (a triad built from each triangle, R = F_a F_b^T). Exact for exact
//    data; with noisy data it trusts the first edge more than the others, so it is not the
//    least-squares answer.
//  * RegisterPointsLeastSquares: Horn's / Umeyama's weighted least-squares solution
//    (Umeyama, "Least-squares estimation of transformation parameters between two point
//    patterns", PAMI 1991, without scale) through the SVD of the cross-covariance, with the
//    reflection fix det(U V^T) = -1 -> flip the last singular direction. Any n >= 3
//    non-collinear points.
#ifndef FREEDOG_KINEMATICS_RIGID_REGISTRATION_H_
#define FREEDOG_KINEMATICS_RIGID_REGISTRATION_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "kinematics/rigid_transform.h"

namespace freedog {

struct RigidRegistrationOptions {
  // Point sets whose spread perpendicular to their best-fit line is below this (m, RMS) are
  // collinear: the rotation about that line is then undetermined and the solvers fail
  // instead of returning an arbitrary answer. LittleDog feet are >= 0.1 m apart, so 1 mm
  // only rejects genuinely degenerate configurations.
  double min_spread_m = 1e-3;

  // The fields for datasets/options_io.h (YAML, --set, the options record).
  template <typename Visitor>
  void VisitFields(Visitor& v) {
    v.Field("min_spread_m", min_spread_m, "point sets flatter than this are collinear [m]");
  }

  bool IsValid(std::string* error) const;
};

struct RigidRegistrationResult {
  bool ok = false;
  Rigid3d T_a_b;             // p_a ~= T_a_b * p_b; identity when !ok
  double rms_error_m = 0.0;  // RMS of |p_a_i - T_a_b p_b_i| (weighted), 0 when !ok
  std::string message;       // why it failed; empty when ok
};

// Closed form for exactly three correspondences (points must not be collinear).
RigidRegistrationResult RegisterThreePoints(const Eigen::Vector3d p_b[3], const Eigen::Vector3d p_a[3],
                                            const RigidRegistrationOptions& options = {});

// Weighted least squares over n >= 3 correspondences. Empty weights mean equal weights;
// weights must be >= 0 with a positive sum. Throws std::invalid_argument for mismatched
// sizes or invalid options (a programming error); degenerate geometry is reported in the
// result instead.
RigidRegistrationResult RegisterPointsLeastSquares(const std::vector<Eigen::Vector3d>& p_b,
                                                   const std::vector<Eigen::Vector3d>& p_a,
                                                   const std::vector<double>& weights = {},
                                                   const RigidRegistrationOptions& options = {});

}  // namespace freedog

#endif  // FREEDOG_KINEMATICS_RIGID_REGISTRATION_H_
