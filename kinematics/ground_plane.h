// Ground plane {p : n . p = d} fitted to points (§4.2: "fitting a plane to the foot-center
// positions at some initial point at which the body orientation is known"). The normal is
// the direction of least scatter (smallest eigenvector of the weighted covariance), which is
// the total-least-squares plane; its sign is chosen to point along `up` (out of the ground).
//
// Fitted to foot *centres* the plane lies one foot radius above the ground; GroundPlane
// keeps that plane and offers the contact plane by shifting d by -r (ShiftedAlongNormal).
#ifndef FREEDOG_KINEMATICS_GROUND_PLANE_H_
#define FREEDOG_KINEMATICS_GROUND_PLANE_H_

#include <string>
#include <vector>

#include <Eigen/Core>

namespace freedog {

struct GroundPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, out of the ground, in W
  double offset = 0.0;                                // d in n . p = d (m)

  // Signed distance of p above the plane (m).
  double SignedDistance(const Eigen::Vector3d& p) const { return normal.dot(p) - offset; }
  // Orthogonal projection of p onto the plane.
  Eigen::Vector3d Project(const Eigen::Vector3d& p) const { return p - SignedDistance(p) * normal; }
  // The parallel plane moved by `distance` along the normal (e.g. -r: centres -> contacts).
  GroundPlane ShiftedAlongNormal(double distance) const { return GroundPlane{normal, offset + distance}; }
};

struct GroundPlaneFitResult {
  bool ok = false;
  GroundPlane plane;
  double rms_error_m = 0.0;  // RMS signed distance of the points from the plane
  std::string message;       // why it failed; empty when ok
};

// Fits a plane to n >= 3 points that are not collinear (the in-plane spread must exceed
// `min_spread_m` along two directions). `up` only fixes the sign of the normal.
GroundPlaneFitResult FitGroundPlane(const std::vector<Eigen::Vector3d>& points,
                                    const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ(),
                                    double min_spread_m = 1e-3);

}  // namespace freedog

#endif  // FREEDOG_KINEMATICS_GROUND_PLANE_H_
