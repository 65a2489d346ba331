#include "estimation/odometry/joint_force_pairing.h"

namespace freedog {

void JointForcePairing::Reset() {
  pending_.reset();
  latest_force_.reset();
  last_joint_t_ns_.reset();
}

std::optional<JointSample> JointForcePairing::AddForce(const FootForceSample& force) {
  latest_force_ = force;
  std::optional<JointSample> out;
  // The tick waiting for this sample (same stamp, or the stream runs late) goes now.
  if (pending_ && force.t_ns >= pending_->t_ns) {
    out = std::move(pending_);
    pending_.reset();
  }
  return out;
}

JointForcePairing::Verdict JointForcePairing::AddJoints(const JointSample& joints,
                                                        std::optional<JointSample>* overdue,
                                                        std::optional<JointSample>* ready) {
  overdue->reset();
  ready->reset();
  if (pending_) {
    *overdue = std::move(pending_);
    pending_.reset();
  }
  if (last_joint_t_ns_ && joints.t_ns <= *last_joint_t_ns_) {
    return joints.t_ns == *last_joint_t_ns_ ? Verdict::kRepeatedStamp : Verdict::kOutOfOrder;
  }
  last_joint_t_ns_ = joints.t_ns;
  if (wait_for_force_ && latest_force_) {
    pending_ = joints;
  } else {
    *ready = joints;
  }
  return Verdict::kAccepted;
}

std::optional<JointSample> JointForcePairing::Flush() {
  std::optional<JointSample> out = std::move(pending_);
  pending_.reset();
  return out;
}

JointForcePairing::Verdict JointForcePairing::AddJoints(
    const JointSample& joints, const std::function<void(const JointSample&)>& process) {
  std::optional<JointSample> overdue, ready;
  const Verdict verdict = AddJoints(joints, &overdue, &ready);
  if (overdue) process(*overdue);
  if (ready) process(*ready);
  return verdict;
}

}  // namespace freedog
