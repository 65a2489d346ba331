#ifndef FREEDOG_DATASETS_SIM_TROT_GAIT_H_
#define FREEDOG_DATASETS_SIM_TROT_GAIT_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "datasets/sim/body_motion.h"
#include "kinematics/robot_model.h"

namespace freedog {

// A trot: the diagonal pairs (FL, HR) and (FR, HL) swing in turn, so that only two feet
// carry the robot at a time. Statically unstable, but at LittleDog's size a short cycle
// (0.5 s) leaves the body too little time to tip over the support diagonal before the
// other pair lands. The thesis ran its line following on such a trot, steered by a scalar
// (§3.3). The plan is kinematic and open loop, like the crawl's: the body follows a
// unicycle path (forward speed along its heading, yaw rate = turn rate scaled by the speed
// ramp) at constant height, and every foothold is the nominal stance point, centred on the
// centre of mass, of the body pose planned for the middle of that foot's stance (the
// "neutral point": the foot then sweeps symmetrically under the body).
struct TrotGaitOptions {
  // Gait cycles (each cycle swings both diagonal pairs once).
  int cycles = 16;
  // Duration of one cycle [s].
  double cycle_duration_s = 0.5;
  // Distance the body advances per cycle at full speed [m]; each foot steps this far.
  double step_length_m = 0.05;
  // Peak foot lift [m].
  double step_height_m = 0.025;
  // Fraction of a half cycle a pair spends in the air; the rest of the half cycle all four
  // feet are down: a double support that damps the roll between the diagonals. On the
  // non-creeping contacts (MjcfOptions) 0.6 rolls the body by 0.12 rad and the 17-cycle trot
  // covers 0.53 m of its 0.8; 0.5 keeps the tilt at 0.011 rad and covers 0.84 m (seed 0).
  double swing_fraction = 0.5;
  // Cycles over which the speed rises from 0 at the start and falls to 0 at the end.
  double ramp_cycles = 1.0;
  // Constant turn rate at full speed [rad/s] (positive turns left); SetTurnRate overrides
  // it from a given time on.
  double turn_rate_rad_s = 0.0;
  // Largest |turn rate| accepted [rad/s] (steering commands are clamped to it).
  double max_turn_rate_rad_s = 1.0;
  // Standing time before the first and after the last cycle [s].
  double settle_s = 0.5;
  // Depth of the foot centres below the body origin [m].
  double foot_depth_m = RobotModel::kNominalFootDepth;

  bool IsValid(std::string* error) const;
};

class TrotGait : public BodyMotion {
 public:
  // com_offset_b: centre of mass relative to the body origin in B at the nominal stance;
  // the footholds are centred on it so that the centre of mass lies on both diagonals.
  // Throws std::invalid_argument for invalid options or a robot without four legs.
  TrotGait(const RobotModel& robot, const TrotGaitOptions& options, const Eigen::Vector3d& com_offset_b);

  double duration_s() const override;
  Eigen::Vector3d initial_body_position() const override;
  MotionPlan PlanAt(double t_s) const override;
  // Half cycles (one diagonal pair's swing each) whose time is over at t.
  int StepsCompletedAt(double t_s) const override;
  int steps_planned() const override { return 2 * options_.cycles; }
  // From t_s on, the body turns at rate * (speed / full speed), rate clamped to
  // ±max_turn_rate. Feet already on the ground keep their footholds; the path and the
  // footholds of later stances are replanned. t_s must not decrease between calls.
  void SetTurnRate(double t_s, double turn_rate_rad_s) override;
  // Length of the planned body path, start to end [m].
  double planned_distance_m() const override;

 private:
  struct PathSample {
    double x = 0.0, y = 0.0, yaw = 0.0, s = 0.0;  // s: path length so far
  };
  // Speed along the path at time t (ramps in and out) [m/s].
  double SpeedAt(double t_s) const;
  // Recomputes path samples from index `first` on with turn rate `rate`.
  void IntegratePath(size_t first, double rate);
  // Footholds of the stances that start after t_s, from the current path.
  void PlanFootholds(double t_s);
  PathSample PathAt(double t_s) const;
  // Start time of the swing of `leg` number k (k = 0: its first swing).
  double SwingStart(int leg, int k) const;
  double SwingDuration() const;

  RobotModel robot_;
  TrotGaitOptions options_;
  Eigen::Vector3d com_offset_b_;
  double body_height_ = 0.0;
  double radius_ = 0.0;
  std::vector<Eigen::Vector3d> stance_b_;  // footholds relative to the centre of mass, in B
  std::vector<int> pair_;                  // 0 for FL/HR, 1 for FR/HL
  double path_dt_ = 0.002;
  std::vector<PathSample> path_;
  double turn_rate_ = 0.0;
  double last_steer_s_ = 0.0;
  // footholds_[leg][k]: where the leg stands before its swing k (k = 0: the start) and,
  // for k = swings, after its last swing.
  std::vector<std::vector<Eigen::Vector2d>> footholds_;
};

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_TROT_GAIT_H_
