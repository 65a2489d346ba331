#ifndef FREEDOG_DATASETS_SIM_CONTACT_TRUTH_H_
#define FREEDOG_DATASETS_SIM_CONTACT_TRUTH_H_

#include <vector>

#include <Eigen/Core>

#include "datasets/sim/mujoco_robot.h"

namespace freedog {

// Ground-truth foot contact and slip, updated every physics step from MuJoCo's contacts.
// Slip is what breaks the stance-foot assumption of every odometry model (thesis §4.1.2 2,
// §4.5): the tangential motion of the material point of the foot that touches the ground.
// Pure rolling of the sphere moves the contact point over the ground but leaves that
// material point at rest, so rolling adds nothing here; only sliding does. The first step of
// each contact (the touchdown impact) is not counted: the foot is then still a swing foot.
// The figure is a path length, and most of it is skid: the gait holds the stance foot
// centres still (it plans point feet) while the short lower leg pitches as the body moves,
// so the sphere turns without rolling and its contact point slides by about r dtheta (the
// conflict §4.2 describes); on top of that MuJoCo's soft contacts let a loaded foot creep
// back and forth as the load moves between the feet. The net displacement of a stance foot
// centre is several times smaller (SimSummary::mean_stance_foot_motion_m).
class ContactTruth {
 public:
  explicit ContactTruth(int num_feet);

  // Reads the contacts of the state in `sim` and accumulates slip over dt_s.
  void Update(const MujocoRobot& sim, double dt_s);
  // Closes the stance phases of the feet still down at the end of a run (for the stance
  // motion figures below).
  void Finish(const MujocoRobot& sim);

  const std::vector<bool>& contact() const { return contact_; }
  // Cumulative slip distance per foot since the start [m].
  const Eigen::VectorXd& slip_m() const { return slip_m_; }
  // Largest tangential contact-point speed seen so far [m/s].
  double max_slip_speed() const { return max_slip_speed_; }
  // Horizontal displacement of a foot centre over one stance phase (touchdown to lift-off,
  // rolling and slip together): mean and maximum over the phases closed so far [m].
  double mean_stance_motion_m() const;
  double max_stance_motion_m() const { return max_stance_motion_m_; }

 private:
  void CloseStance(int foot, const Eigen::Vector3d& centre_w);

  std::vector<bool> contact_;
  Eigen::VectorXd slip_m_;
  double max_slip_speed_ = 0.0;
  std::vector<Eigen::Vector3d> touchdown_w_;  // foot centre at the current stance's start
  double stance_motion_sum_m_ = 0.0;
  double max_stance_motion_m_ = 0.0;
  int stance_phases_ = 0;
};

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_CONTACT_TRUTH_H_
