// Odometry I, the "naive" point-contact model (§4.1).
//
// Stance feet are ball joints fixed in W at the foot-sphere centre. Each tick the body pose
// solves R_w_b p_b_f_i(q) + p_w_b = p_w_f_i over the support feet (rigid registration): the
// closed form for three feet, least squares (Horn/Umeyama) for four. Flight feet follow by
// forward kinematics; a touching-down foot is anchored at T_w_b * p_b_f(q); a lifting foot is
// released (leg_odometry.h, support rule). The foot-sphere roll (§4.1.2 1a) and slip (1b) are
// not modelled: that is the point of this baseline.
//
// Fewer than three support feet (e.g. a trot, which the thesis excludes in §4.1 footnote 1):
// the body pose is *held* (not propagated: without a dynamics model any propagation would be
// a guess), status kTooFewStanceFeet; feet still in stance keep their anchors, so tracking
// resumes consistently once three feet are down again.
#ifndef FREEDOG_ESTIMATION_ODOMETRY_NAIVE_ODOMETRY_H_
#define FREEDOG_ESTIMATION_ODOMETRY_NAIVE_ODOMETRY_H_

#include <string>

#include "estimation/odometry/leg_odometry.h"
#include "kinematics/rigid_registration.h"
#include "kinematics/robot_model.h"

namespace freedog {

struct NaiveOdometryOptions {
  // Three support feet: the thesis' closed form (true) or least squares like four feet
  // (false). Both are exact for exact data; least squares spreads noise over the three feet
  // instead of trusting the first edge of the triangle most.
  bool closed_form_for_three = true;
  // Which feet count as support over an interval (leg_odometry.h).
  SupportRule support_rule = SupportRule::kStanceAtBothTicks;
  // Degeneracy threshold of the registration (collinear feet).
  RigidRegistrationOptions registration;

  // The fields for datasets/options_io.h (YAML, --set, the options record).
  template <typename Visitor>
  void VisitFields(Visitor& v) {
    v.Field("closed_form_for_three", closed_form_for_three,
            "closed-form pose from exactly three feet (§4.1)");
    v.Enum("support_rule", support_rule,
           {{"stance_at_both_ticks", SupportRule::kStanceAtBothTicks},
            {"stance_at_previous_tick", SupportRule::kStanceAtPreviousTick}},
           "which feet support the body over a tick");
    v.Group("registration", registration);
  }

  bool IsValid(std::string* error) const;
};

class NaiveOdometry : public LegOdometry {
 public:
  // Throws std::invalid_argument if the options are invalid or the robot has not 4 legs.
  NaiveOdometry(const RobotModel& robot, const NaiveOdometryOptions& options = {});

  const char* name() const override { return "naive"; }
  LegOdometryStatus Initialize(int64_t t_ns, const Rigid3d& T_w_b, const Eigen::VectorXd& q,
                               const FootFlags& stance) override;
  LegOdometryStatus Update(const LegOdometryInput& input) override;
  const LegOdometryState& state() const override { return state_; }
  const NaiveOdometryOptions& options() const { return options_; }

 private:
  LegOdometryStatus Fail(LegOdometryStatus status, std::string message);

  RobotModel robot_;
  NaiveOdometryOptions options_;
  LegOdometryState state_;
  bool initialized_ = false;
};

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_ODOMETRY_NAIVE_ODOMETRY_H_
