#include "datasets/sim/body_motion.h"

#include <glog/logging.h>

#include "kinematics/leg_ik.h"

namespace freedog {

Eigen::VectorXd JointTargetsForPlan(const RobotModel& robot, const MotionPlan& plan,
                                    const Eigen::VectorXd& q_seed, int* ik_failures) {
  Eigen::VectorXd q = q_seed;
  const Eigen::Quaterniond q_b_w = plan.q_w_b.conjugate();
  for (int l = 0; l < robot.num_legs(); ++l) {
    const LegModel& leg = robot.leg(l);
    const Eigen::Vector3d p_b_f = q_b_w * (plan.p_w_f[l] - plan.p_w_b);
    const Eigen::Vector3d seed = q_seed.segment<3>(leg.first_joint_index);
    const LegIkResult ik = SolveLegIk(leg, p_b_f, seed);
    if (ik.status == LegIkStatus::kOk) {
      q.segment<3>(leg.first_joint_index) = ik.q;
    } else {
      if (ik_failures) ++*ik_failures;
      LOG_EVERY_N(WARNING, 100) << "JointTargetsForPlan: IK failed for leg " << leg.name << ": "
                                << ik.message;
    }
  }
  return q;
}

}  // namespace freedog
