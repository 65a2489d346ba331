#ifndef FREEDOG_DATASETS_SIM_CONTACT_TRUTH_H_
#define FREEDOG_DATASETS_SIM_CONTACT_TRUTH_H_

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "datasets/measurements.h"
#include "datasets/sim/mujoco_robot.h"

namespace freedog {

struct ContactTruthOptions {
  // Window over which the contact point's motion is summed before its length is taken
  // [physics steps]. The stiff contacts vibrate at the physics rate with a tangential speed of
  // a few 0.1 mm/s and no net motion; summing the path at 1 kHz would count that vibration as
  // slip (≈ 2 cm per foot over a 40-step walk), 10 ms windows cancel it and keep any sliding
  // that lasts longer than 10 ms.
  int window_steps = 10;
  // Contact gaps up to this long do not end a stance [s]: a lightly loaded foot chatters on
  // and off the ground at the physics rate while it unloads before a lift-off.
  double bridge_gap_s = 0.02;
  // A stance whose contact point slides more than this is a slip event [m].
  double slip_event_m = 0.002;
};

// Ground-truth foot contact, sliding and rolling, updated every physics step from MuJoCo's
// contacts. The stance-foot assumption of every odometry model (thesis §4.1.2, §4.5) is that
// the material point of the foot that touches the ground does not move. Per foot:
//  - sliding: the tangential velocity of that material point, v_m = v_c + w x (-r n), summed;
//  - rolling: the motion of the contact point over the ground caused by the foot turning,
//    r (w x n) (§4.2: a sphere rolled through theta moves its centre r theta), summed.
// Both are path lengths in 10 ms windows (options above). The first physics step of each
// stance (the touchdown impact) is not counted: the foot is then still a swing foot.
class ContactTruth {
 public:
  ContactTruth(const std::vector<std::string>& foot_names, const ContactTruthOptions& options = {});

  // Reads the contacts of the state in `sim` (at time t_ns) and accumulates over dt_s.
  void Update(const MujocoRobot& sim, int64_t t_ns, double dt_s);
  // Closes the stance phases of the feet still down at the end of a run.
  void Finish();

  // MuJoCo's raw contact flags of the current step.
  const std::vector<bool>& contact() const { return contact_; }
  // Cumulative sliding and rolled distance per foot since the start [m].
  const Eigen::VectorXd& slip_m() const { return slip_m_; }
  const Eigen::VectorXd& roll_m() const { return roll_m_; }
  // Closed stance phases, in order of closing.
  const std::vector<StanceSample>& stances() const { return stances_; }
  // True if foot `foot` is in a stance at t_ns by the closed stances (gaps bridged): the
  // contact flag truth/contacts.csv carries.
  bool InStance(int foot, int64_t t_ns) const;
  // Horizontal displacement of a foot centre over a stance (rolling and slip together):
  // mean and maximum over the stances closed so far [m].
  double mean_stance_motion_m() const;
  double max_stance_motion_m() const;
  double mean_stance_slide_m() const;
  double mean_stance_roll_m() const;
  int slip_events() const;
  // Where each stance began: the foot centre's x-y at touchdown, in W.
  const std::vector<Eigen::Vector2d>& touchdowns() const { return touchdowns_; }

 private:
  struct Open {
    bool active = false;
    int64_t t_start_ns = 0;
    int64_t t_last_contact_ns = 0;  // last step in contact (a gap runs from here)
    Eigen::Vector3d centre_start_w = Eigen::Vector3d::Zero();
    Eigen::Vector3d centre_last_w = Eigen::Vector3d::Zero();
    double slide_m = 0.0;
    double roll_m = 0.0;
  };
  void FlushWindow(int foot);
  void Close(int foot);

  std::vector<std::string> foot_names_;
  ContactTruthOptions options_;
  std::vector<bool> contact_;
  Eigen::VectorXd slip_m_;
  Eigen::VectorXd roll_m_;
  std::vector<Eigen::Vector3d> slide_window_;
  std::vector<Eigen::Vector3d> roll_window_;
  std::vector<Open> open_;
  std::vector<StanceSample> stances_;
  std::vector<std::vector<std::pair<int64_t, int64_t>>> intervals_;  // per foot, closed stances
  int64_t step_ = 0;
  std::vector<Eigen::Vector2d> touchdowns_;
};

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_CONTACT_TRUTH_H_
