#ifndef FREEDOG_DATASETS_SIM_CRAWL_GAIT_H_
#define FREEDOG_DATASETS_SIM_CRAWL_GAIT_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "datasets/sim/body_motion.h"
#include "datasets/sim/terrain.h"
#include "kinematics/robot_model.h"

namespace freedog {

// One footstep target for the crawl: which leg steps and where its foot centre lands, in W
// (x-y; the ground is flat, so the height is the foot radius). A footstep planner produces
// these (§5.3.2: the A* planner's footstep trajectory).
struct Footstep {
  std::string leg;  // foot name, e.g. "fl"
  Eigen::Vector2d p_w = Eigen::Vector2d::Zero();
};

// A statically stable crawl: one foot at a time, the body first shifted so that the centre
// of mass lies inside the triangle of the three supporting feet, then the foot lifted and
// placed one step ahead (thesis §4.4 trial: 40 crawl steps of 8 cm in about 55 s). The plan
// is kinematic and open loop, as a host program sending joint targets would be: body and
// feet trajectories in W, turned into joint targets by leg IK from the planned body pose.
struct CrawlGaitOptions {
  // Number of single-foot steps. 40 steps = 10 gait cycles (thesis Fig. 4.5).
  int steps = 40;
  // Forward step of each foot [m]; the body advances the same per gait cycle.
  double step_length_m = 0.08;
  // Peak foot lift above the ground during a swing [m].
  double step_height_m = 0.03;
  // Duration of one single-foot step [s]: 40 steps in 55 s.
  double step_duration_s = 1.375;
  // Fraction of a step spent shifting the body (all four feet down) before the lift.
  double shift_fraction = 0.36;
  // Fraction of a step spent swinging the foot; the rest is spent standing after touchdown.
  double swing_fraction = 0.52;
  // Share of the swing at its start (and the same at its end) during which the foot only
  // rises (lowers) before it moves forward: 0 moves it forward from lift-off on, which is
  // fine on flat ground; on bumps a foot that moves forward at once drags over the slope
  // ahead of it.
  double swing_lift_fraction = 0.0;
  // Smallest distance kept between the centre of mass (projected on the ground) and the
  // edges of the support triangle [m]. The body only moves as far toward the triangle's
  // incentre as this requires (the triangles of this stance have inradii of about 4 cm).
  double stability_margin_m = 0.02;
  // Standing time before the first step and after the last [s], so that the robot settles
  // on its feet and the dataset starts and ends at rest (after the last step the body
  // recentres over the four feet during this time).
  double settle_s = 0.5;
  // Depth of the foot centres below the body origin [m] (RobotModel's nominal stance).
  double foot_depth_m = RobotModel::kNominalFootDepth;
  // Replan every step from the feet where the host measures them (BodyMotion::SetMeasuredFeet:
  // mocap body pose and joint encoders), each foot on the terrain at its measured x-y, instead
  // of where the open-loop plan put them. The rolling feet carry the stance feet 1-2.5 cm ahead
  // of their planned footholds over a few steps (walk_straight seed 0, step 8); on flat ground
  // that is harmless, on the bumps the ground under a foot 2 cm off differs from the planned
  // height by up to 1 cm, the stance legs then tilt the body by 3-6 degrees and the next swing
  // foot ends 7 mm above the ground (walk_rough seed 0 fell at step 11). With the feedback the
  // support triangle, the body height and the stance legs' targets are those of the real feet,
  // and the body is brought back over them during the shift. Off by default (the flat walks
  // stay open loop); walk_rough sets it.
  bool measured_feet = false;
  // Order in which the legs step (by foot name): a lateral-sequence crawl, each hind foot
  // followed by the front foot on the same side.
  std::vector<std::string> leg_order = {"hr", "fr", "hl", "fl"};
  // Footsteps to walk instead of `steps` straight steps of step_length (then steps and
  // leg_order are ignored): executed in order, one crawl step each, from the nominal stance
  // at the origin. The body turns with the feet: its yaw follows the heading of the line
  // from the hind feet's midpoint to the front feet's, relative to the start.
  std::vector<Footstep> footsteps;

  bool IsValid(std::string* error) const;
};

// The body stays level; its yaw is 0 throughout for straight steps, and follows the feet for
// given footsteps.
class CrawlGait : public BodyMotion {
 public:
  // com_offset_b: centre of mass relative to the body origin, in B, at the nominal stance
  // (the camera boom and camera move it back; the gait compensates by shifting the body).
  // Throws std::invalid_argument for invalid options or an unknown leg in leg_order.
  // `terrain` (optional, not owned, must outlive the gait): footholds are planned on its
  // surface and the body's height follows the mean height of the feet's ground.
  CrawlGait(const RobotModel& robot, const CrawlGaitOptions& options, const Eigen::Vector3d& com_offset_b,
            const Terrain* terrain = nullptr);

  // Total duration: settle + steps * step_duration + settle [s].
  double duration_s() const override;
  // Body position at t = 0 (feet on the ground at the nominal stance).
  Eigen::Vector3d initial_body_position() const override;
  // The plan at time t (clamped to [0, duration]).
  MotionPlan PlanAt(double t_s) const override;
  // Steps whose time is over at t.
  int StepsCompletedAt(double t_s) const override;
  int steps_planned() const override { return options_.steps; }
  // Steering (straight steps only; given footsteps ignore it). The first call in a step
  // latches that step's turn: the gait's heading turns by turn_rate * step_duration (clamped
  // to +-kCrawlMaxTurnRate), the swing foot lands at its place in the turned stance, the
  // body turns with the gait frame, and later steps go straight on until their own first call.
  // Called within a control period of the step's start, the replanned body shift differs
  // from the old one by micrometres so far, so the plan never jumps.
  void SetTurnRate(double t_s, double turn_rate_rad_s) override;
  // Feedback of the measured foot centres in W (legs() order), used if
  // options.measured_feet: the first call in a step replans that step and the later ones from
  // these feet (each set on the terrain at its x-y), keeping the planned body pose where it
  // was; the stance feet of the plan move from their planned to their measured places during
  // the body shift, so the joint targets never jump. Later calls in the same step are ignored.
  void SetMeasuredFeet(double t_s, const std::vector<Eigen::Vector3d>& feet_w) override;
  // JointTargetsForPlan(PlanAt(t)).
  Eigen::VectorXd JointTargetsAt(double t_s, const Eigen::VectorXd& q_seed, int* ik_failures = nullptr) const;

 private:
  struct Step {
    int leg = 0;
    Eigen::Vector2d body_from = Eigen::Vector2d::Zero();
    Eigen::Vector2d body_to = Eigen::Vector2d::Zero();
    Eigen::Vector3d foot_from = Eigen::Vector3d::Zero();
    Eigen::Vector3d foot_to = Eigen::Vector3d::Zero();
    double yaw_from = 0.0;
    double yaw_to = 0.0;
    double body_z_from = 0.0;
    double body_z_to = 0.0;
    std::vector<Eigen::Vector3d> feet_before;  // all feet at the start of the step
    // Where the previous plan had the feet at the start of the step, if the step was replanned
    // from measured feet (feet_before); the plan blends from these to those during the shift.
    std::vector<Eigen::Vector3d> feet_planned;
    // The feet at their nominal footholds (before the search for flat ground) after the step:
    // the stance whose heading the body's yaw follows.
    std::vector<Eigen::Vector3d> nominal_after;
    // The gait frame after this step (straight steps): origin and heading in W.
    Eigen::Vector2d frame_origin = Eigen::Vector2d::Zero();
    double frame_heading = 0.0;
  };
  // (Re)plans steps first..end, step `first` turning by turn_rate * step_duration and the
  // rest straight on from it; then the final stance.
  void PlanSteps(int first, double turn_rate_rad_s);
  // Step index under way at t (-1 before the first).
  int StepIndexAt(double t_s) const;

  RobotModel robot_;
  CrawlGaitOptions options_;
  Eigen::Vector3d com_offset_b_;
  double body_height_ = 0.0;
  std::vector<Eigen::Vector3d> stance_b_;  // nominal foot centres in B
  std::vector<Step> steps_;
  std::vector<Eigen::Vector3d> final_feet_;
  Eigen::Vector2d final_body_ = Eigen::Vector2d::Zero();    // body after the last step
  Eigen::Vector2d centred_body_ = Eigen::Vector2d::Zero();  // body recentred at the end
  double final_yaw_ = 0.0;
  double final_body_z_ = 0.0;
  const Terrain* terrain_ = nullptr;
  // Foot centre on the ground at (x, y), and the body height over a set of feet.
  Eigen::Vector3d FootOnGround(const Eigen::Vector2d& p_xy) const;
  // The nominal stance's foot centres on the ground, the body at the origin.
  std::vector<Eigen::Vector3d> InitialFeet() const;
  double BodyHeightOver(const std::vector<Eigen::Vector3d>& feet) const;
  // z, or on rough ground lower if needed, so that the body at (body, z) with yaw `yaw` reaches
  // every foot of `before` and of `after`.
  double ReachableBodyHeight(double z, const Eigen::Vector2d& body, double yaw,
                             const std::vector<Eigen::Vector3d>& before,
                             const std::vector<Eigen::Vector3d>& after) const;
  Eigen::VectorXd q_nominal_;                   // joints of the nominal stance (IK seeds)
  std::vector<int> order_;                      // leg of each step
  std::vector<int> order_slot_;                 // position of each step's leg in leg_order
  double heading0_ = 0.0;                       // heading of the initial stance's feet
  int latched_step_ = -1;                       // last step whose turn was set by SetTurnRate
  double latched_turn_ = 0.0;                   // its turn rate [rad/s]
  int measured_step_ = -1;                      // last step replanned from measured feet
  std::vector<Eigen::Vector3d> measured_feet_;  // its feet, on the terrain
};

// Maximum turn of a crawl step [rad/s] x step duration: the steering clamp of the crawl.
inline constexpr double kCrawlMaxTurnRate = 0.1;

// Point that keeps at least `margin` from every edge of triangle (a, b, c), as close to
// `preferred` as a move toward the incentre allows (the incentre itself if the triangle's
// inradius is smaller than the margin). Exposed for testing.
Eigen::Vector2d StableComTarget(const Eigen::Vector2d& preferred, const Eigen::Vector2d& a,
                                const Eigen::Vector2d& b, const Eigen::Vector2d& c, double margin);

// Signed distance of p from the nearest edge of triangle (a, b, c): positive inside.
double SupportMargin(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                     const Eigen::Vector2d& c);

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_CRAWL_GAIT_H_
