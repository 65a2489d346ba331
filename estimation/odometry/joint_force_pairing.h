// Pairs each joint tick with the foot-force sample of the same instant. The replay yields
// joints before feet at equal stamps (replay.h), and a contact decision wants both, so a
// joint tick waits until the force sample with its stamp (or a later one) arrives, or until
// the next joint tick shows that it never will. Joint samples that do not advance in time
// (a repeated or an older stamp) are refused here, for every estimator alike.
#ifndef FREEDOG_ESTIMATION_ODOMETRY_JOINT_FORCE_PAIRING_H_
#define FREEDOG_ESTIMATION_ODOMETRY_JOINT_FORCE_PAIRING_H_

#include <cstdint>
#include <functional>
#include <optional>

#include "datasets/measurements.h"

namespace freedog {

class JointForcePairing {
 public:
  enum class Verdict { kAccepted, kRepeatedStamp, kOutOfOrder };

  // wait_for_force: hold joint ticks for their force sample once a force stream is seen.
  explicit JointForcePairing(bool wait_for_force = true) : wait_for_force_(wait_for_force) {}
  void Reset();

  // A foot-force sample; returns the joint tick that was waiting for it, if any.
  std::optional<JointSample> AddForce(const FootForceSample& force);
  // A joint sample. *overdue receives a tick whose force sample never came (process it
  // first; it is delivered even when this sample is refused); *ready this tick when it need
  // not wait (never for a refused sample).
  Verdict AddJoints(const JointSample& joints, std::optional<JointSample>* overdue,
                    std::optional<JointSample>* ready);
  // The same, handing the ticks to `process` in that order.
  Verdict AddJoints(const JointSample& joints, const std::function<void(const JointSample&)>& process);
  // The tick still waiting at the end of the stream.
  std::optional<JointSample> Flush();

  const FootForceSample* latest_force() const { return latest_force_ ? &*latest_force_ : nullptr; }

 private:
  bool wait_for_force_ = true;
  std::optional<JointSample> pending_;
  std::optional<FootForceSample> latest_force_;
  std::optional<int64_t> last_joint_t_ns_;
};

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_ODOMETRY_JOINT_FORCE_PAIRING_H_
