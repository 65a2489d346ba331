// Odometry III, the kinodynamic rolling-contact model (§4.3).
//
// Joint velocities (JointVelocityFilter) and the stance set feed the closed-chain model
// (KinodynamicChainSolver), which returns the body twist and the stance feet's angular
// velocities; those are integrated over each 100 Hz interval:
//   R_w_b  <- R_w_b Exp(omega_b dt)                  (no IMU: orientation is integrated)
//   p_w_fc <- p_w_fc + R_w_b (omega_f x r n_b) dt    (§4.3.3, rolling feet)
//   p_w_b  <- mean_i (p_w_fc_i - R_w_b p_b_f_i(q))   ("as done in the previous two methods")
//            or p_w_b + R_w_b v_b dt (kIntegrateBodyVelocity).
// The thesis integrated with Euler steps and blames them for its drift (§4.4); kMidpoint is
// the on-manifold explicit midpoint rule: evaluate the model at the interval midpoint
// (joint angles interpolated, orientation advanced half a step) and apply that twist over the
// whole step through the exponential map. Euler is first order in dt, midpoint second.
//
// Both integrators see the same joint stream: the readings with the gear flank switches of
// the stance legs removed (EncoderStepFilter, §4.5), since a switch steps the motor-side
// encoder by the backlash while the link stays put, and integrated as motion it dominates
// the error (walk_straight 13.4 -> 6.1 cm). On raw readings the midpoint rule is the worse
// one: a step's second-order term (1/2) dJ/dq b^2 does not change sign with the step, the
// integrators evaluate it at different configurations, and on the walk the midpoint's adds
// +0.3 degrees of yaw to the steps' +7 to +23. Without the steps, the integrators differ by
// Euler's truncation error alone (~0.07 degrees of yaw over the walk, the same on every seed,
// with or without sensor noise), far below what stance-foot creep leaves (6 cm, -6 to -9
// degrees; horizontal creep of three stance feet is indistinguishable from planar body motion
// for any leg kinematics), so which integrator ends closer there is set by the creep's sign.
//
// The chain system defaults to every stance foot chained to every body point: the system
// exactly as §4.3.2 lists it is rank deficient (kinodynamic_chain_solver.h) and drifts.
// Needs >= 3 stance feet (§4.3.2); with fewer the pose is held (kTooFewStanceFeet).
#ifndef FREEDOG_ESTIMATION_ODOMETRY_KINODYNAMIC_ODOMETRY_H_
#define FREEDOG_ESTIMATION_ODOMETRY_KINODYNAMIC_ODOMETRY_H_

#include <string>

#include <Eigen/Core>

#include "estimation/odometry/joint_velocity_filter.h"
#include "estimation/odometry/kinodynamic_chain_solver.h"
#include "estimation/odometry/leg_odometry.h"
#include "kinematics/robot_model.h"

namespace freedog {

struct KinodynamicOdometryOptions {
  enum class Integrator {
    kEuler,     // the thesis: model evaluated at the start of the interval
    kMidpoint,  // on-manifold explicit midpoint (second order)
  };
  enum class BodyPosition {
    kFromFootCentres,        // §4.3.3: body placed on the integrated foot centres
    kIntegrateBodyVelocity,  // integrate the body-centre velocity of the chain model
  };
  enum class GroundNormal {
    kFitAtInitialization,  // plane through the stance foot centres at Initialize (>= 3 feet)
    kGiven,                // use ground_normal_w
  };

  // Which feet count as support over an interval (leg_odometry.h).
  SupportRule support_rule = SupportRule::kStanceAtBothTicks;
  // Midpoint by default: on the noise-free crawl it is ~1000x closer than Euler for twice
  // the cost (kinodynamic_odometry_test).
  Integrator integrator = Integrator::kMidpoint;
  // On the feet by default (§4.3.3); integrating the body velocity makes Euler's error enter
  // the position directly.
  BodyPosition body_position = BodyPosition::kFromFootCentres;
  GroundNormal ground_normal = GroundNormal::kFitAtInitialization;
  // Used with kGiven (normalised on use).
  Eigen::Vector3d ground_normal_w = Eigen::Vector3d::UnitZ();
  // Intervals longer than this (s) are not integrated (a velocity over a long gap is
  // meaningless): the pose is held and the tick reported kBadTimestamp. 0.1 s = 10 ticks.
  double max_interval_s = 0.1;
  // The closed-chain system (which chains, pivot, body points, weights).
  KinodynamicChainOptions chains;
  // Raw differences by default: they are the exact mean velocity over each interval, so the
  // integration error is the integrator's alone; filtered rates trade lag for noise.
  JointVelocityFilterOptions joint_velocity;
  // Flank switches removed from the stance legs' readings before the rates are formed
  // (step_threshold_rad = 0 integrates the raw readings, as the thesis did). On by default:
  // simulated walk_straight seeds 0-9, median final error 13.4 -> 6.1 cm (Euler) and
  // 13.8 -> 6.1 cm (midpoint), trot_straight 34.1 -> 27.2 cm; without backlash the
  // medians stay 6.6 cm (a few samples trip it, changing single seeds by < 0.1 cm).
  EncoderStepFilterOptions flank_steps;

  // The fields for datasets/options_io.h (YAML, --set, the options record).
  template <typename Visitor>
  void VisitFields(Visitor& v) {
    v.Enum("support_rule", support_rule,
           {{"stance_at_both_ticks", SupportRule::kStanceAtBothTicks},
            {"stance_at_previous_tick", SupportRule::kStanceAtPreviousTick}},
           "which feet support the body over a tick");
    v.Enum("integrator", integrator, {{"euler", Integrator::kEuler}, {"midpoint", Integrator::kMidpoint}},
           "integration rule");
    v.Enum("body_position", body_position,
           {{"from_foot_centres", BodyPosition::kFromFootCentres},
            {"integrate_body_velocity", BodyPosition::kIntegrateBodyVelocity}},
           "how the body position follows");
    v.Enum("ground_normal", ground_normal,
           {{"fit_at_initialization", GroundNormal::kFitAtInitialization}, {"given", GroundNormal::kGiven}},
           "ground normal source");
    v.Field("ground_normal_w", ground_normal_w, "given ground normal in W");
    v.Field("max_interval_s", max_interval_s, "longest tick interval integrated [s]");
    v.Group("chains", chains);
    v.Group("joint_velocity", joint_velocity);
    v.Group("flank_steps", flank_steps);
  }

  bool IsValid(std::string* error) const;
};

class KinodynamicOdometry : public LegOdometry {
 public:
  // Throws std::invalid_argument for invalid options or a robot without 4 legs.
  KinodynamicOdometry(const RobotModel& robot, const KinodynamicOdometryOptions& options = {});

  const char* name() const override { return "kinodynamic"; }
  LegOdometryStatus Initialize(int64_t t_ns, const Rigid3d& T_w_b, const Eigen::VectorXd& q,
                               const FootFlags& stance) override;
  // input.q_w_b is ignored (the model integrates its own orientation).
  LegOdometryStatus Update(const LegOdometryInput& input) override;
  const LegOdometryState& state() const override { return state_; }
  // Velocities of the last integrated interval (at its start for Euler, midpoint otherwise).
  const KinodynamicVelocities& last_velocities() const { return last_velocities_; }
  // The stance legs' flank-step filter (steps removed and restored so far).
  const EncoderStepFilter& flank_steps() const { return flank_steps_; }
  const Eigen::Vector3d& ground_normal_w() const { return n_w_; }
  const KinodynamicOdometryOptions& options() const { return options_; }

 private:
  LegOdometryStatus Fail(LegOdometryStatus status, std::string message);

  RobotModel robot_;
  KinodynamicOdometryOptions options_;
  KinodynamicChainSolver solver_;
  JointVelocityFilter joint_velocity_;
  EncoderStepFilter flank_steps_;
  LegOdometryState state_;
  Eigen::VectorXd q_prev_;  // joint angles of the last tick, flank steps removed
  Eigen::Vector3d n_w_ = Eigen::Vector3d::UnitZ();
  KinodynamicVelocities last_velocities_;
  bool initialized_ = false;
};

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_ODOMETRY_KINODYNAMIC_ODOMETRY_H_
