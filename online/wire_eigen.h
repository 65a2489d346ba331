// The wire schema's vectors and quaternions (online/proto/freedog.proto) to and from Eigen,
// component for component (a quaternion is not renormalised: what was sent is what is read).
#ifndef FREEDOG_ONLINE_WIRE_EIGEN_H_
#define FREEDOG_ONLINE_WIRE_EIGEN_H_

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "freedog.pb.h"

namespace freedog {

inline Eigen::Vector3d ToEigen(const wire::Vector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }
inline Eigen::Quaterniond ToEigen(const wire::Quaternion& q) {
  return Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z());
}

inline void FromEigen(const Eigen::Vector3d& v, wire::Vector3* out) {
  out->set_x(v.x());
  out->set_y(v.y());
  out->set_z(v.z());
}
inline void FromEigen(const Eigen::Quaterniond& q, wire::Quaternion* out) {
  out->set_w(q.w());
  out->set_x(q.x());
  out->set_y(q.y());
  out->set_z(q.z());
}

}  // namespace freedog

#endif  // FREEDOG_ONLINE_WIRE_EIGEN_H_
