// Contact geometry of a spherical foot on a locally planar ground (§4.2).
//
// The LittleDog's feet are spheres of radius r ~ 1 cm. With a ground normal n (unit, pointing
// out of the ground, expressed in the same frame as the foot centre) the contact point is the
// point of the sphere furthest along -n:
//     p_contact = p_centre - r n.
// Expressed in the foot frame F (origin at the sphere centre) the same point is
//     p_f_contact = -r R_b_f^T n_b,
// which moves over the foot surface as the lower leg turns: this is what makes a stance foot
// roll instead of pivoting about a fixed point (§4.2, "rolling contact"). Templated for Jets.
#ifndef FREEDOG_KINEMATICS_FOOT_CONTACT_H_
#define FREEDOG_KINEMATICS_FOOT_CONTACT_H_

#include <Eigen/Core>

#include "kinematics/rigid_transform.h"
#include "kinematics/rotation.h"

namespace freedog {

// Contact point in the frame of p_centre and n (world or body): p_centre - r n.
// n must be a unit vector.
template <typename T>
Vector3<T> ContactPoint(const Vector3<T>& p_centre, const Vector3<T>& n, double radius) {
  return p_centre - n * T(radius);
}

// Contact point in foot coordinates for a ground normal n_b in the body frame, given the
// foot orientation R_b_f: -r R_b_f^T n_b.
template <typename T>
Vector3<T> ContactPointInFoot(const Matrix3<T>& R_b_f, const Vector3<T>& n_b, double radius) {
  return -(R_b_f.transpose() * n_b) * T(radius);
}

// Same, from the foot pose T_b_f (only its rotation matters).
template <typename T>
Vector3<T> ContactPointInFoot(const Rigid3<T>& T_b_f, const Vector3<T>& n_b, double radius) {
  return -(T_b_f.q.conjugate() * n_b) * T(radius);
}

// Contact point in B from the foot pose: T_b_f * p_f_contact (= p_b_f - r n_b).
template <typename T>
Vector3<T> ContactPointInBody(const Rigid3<T>& T_b_f, const Vector3<T>& n_b, double radius) {
  return T_b_f * ContactPointInFoot<T>(T_b_f, n_b, radius);
}

// Displacement of the sphere centre when the foot rolls without slipping by the small
// rotation vector phi (in the frame of n): the centre moves by phi x (r n), i.e. the rolled
// arc length r |phi| along the ground, perpendicular to the rotation axis (§4.2, r theta).
template <typename T>
Vector3<T> RollingCentreDisplacement(const Vector3<T>& phi, const Vector3<T>& n, double radius) {
  return phi.cross(Vector3<T>(n * T(radius)));
}

}  // namespace freedog

#endif  // FREEDOG_KINEMATICS_FOOT_CONTACT_H_
