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
  // A stance whose loaded contact point slides farther than this is a slip event [m].
  double slip_event_m = 0.002;
  // A stance's slide counts only while the foot carries at least this normal force [N]
  // (0: always). A foot unloading before lift-off carries a few newtons or less and is
  // dragged as the swing begins: on grippy ground the crawl's feet slide 2-4 mm in the last
  // 0.15 s of a stance, and counting that made 65 % of walk_straight's stances slip events
  // at 2 mm. The simulation sets a quarter of one foot's share of the weight (m g / 16,
  // 1.8 N on the nominal robot, near the contact detector's 1.5 N release threshold).
  double min_load_n = 0.0;
};

// Ground-truth foot contact, sliding and rolling, updated every physics step from MuJoCo's
// contacts. The stance-foot assumption of every odometry model (thesis §4.1.2, §4.5) is that
// the material point of the foot that touches the ground does not move. Per foot:
//  - sliding: the tangential velocity of that material point, v_m = v_c + w x (-r n), summed;
//  - rolling: the motion of the contact point over the ground caused by the foot turning,
//    r (w x n) (§4.2: a sphere rolled through theta moves its centre r theta), summed.
// The cumulative slip_m() and roll_m() are path lengths in 10 ms windows (options above).
// A stance's slide_m is how far its material contact point got, while loaded (min_load_n),
// from where it stood: the largest |integral of v_m dt|. The stiff contacts make loaded feet
// rock back and forth by a few 0.1 mm (windowed path 1-4 mm, net under 0.5 mm on grippy
// ground), which a path length would count as slip. The first physics step of each stance
// (the touchdown impact) is not counted: the foot is then still a swing foot.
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
    Eigen::Vector3d slide_w = Eigen::Vector3d::Zero();  // loaded sliding so far, a vector
    double slide_m = 0.0;                               // largest |slide_w| so far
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
