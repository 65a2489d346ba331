// Odometry II, first approximation of rolling contact (§4.2).
//
// The feet are oriented spheres of radius r. With the ground normal n (W) the contact point
// of foot i is the sphere point with normal -n. The body orientation R_w_b is supplied each
// tick (IMU onboard estimate or mocap); the foot orientation follows the leg,
// R_w_f = R_w_b R_b_f(q). Between two ticks the contact point moves over the sphere through
// the angle theta between the two contact points seen in the foot frame, and the foot centre
// rolls the arc r theta along the line where the great circle through them meets the ground
// plane (§4.2.1, Fig. 4.1). The body position is then the least-squares solution of
// R_w_b p_b_f_i + p_w_b = p_w_f_i over the support feet, i.e. the mean of
// p_w_f_i - R_w_b p_b_f_i; one support foot is enough (§4.2.2), so trots are tracked.
//
// The ground normal is fitted to the stance foot centres at initialisation (needs >= 3 stance
// feet and the known initial pose), or given.
#ifndef FREEDOG_ESTIMATION_ODOMETRY_ROLLING_CONTACT_ODOMETRY_H_
#define FREEDOG_ESTIMATION_ODOMETRY_ROLLING_CONTACT_ODOMETRY_H_

#include <array>
#include <string>

#include <Eigen/Core>

#include "estimation/odometry/leg_odometry.h"
#include "kinematics/ground_plane.h"
#include "kinematics/robot_model.h"

namespace freedog {

struct RollingContactOdometryOptions {
  enum class GroundNormal {
    kFitAtInitialization,  // §4.2.1: plane through the stance foot centres at Initialize
    kGiven,                // use ground_normal_w
  };
  enum class RollUpdate {
    // The thesis' construction: arc r theta along the great-circle / ground-plane
    // intersection (§4.2.1).
    kContactArc,
    // The incremental foot rotation dphi = Log(R_w_f1 R_w_f0^T) moves the centre by
    // dphi x (r n) (RollingCentreDisplacement). Equal to kContactArc to first order in
    // dphi; it differs at second order when the foot also spins about n.
    kIncrementalRotation,
  };

  // Which feet count as support over an interval (leg_odometry.h).
  SupportRule support_rule = SupportRule::kStanceAtBothTicks;
  GroundNormal ground_normal = GroundNormal::kFitAtInitialization;
  // Used with kGiven (normalised on use). Flat floor: +z.
  Eigen::Vector3d ground_normal_w = Eigen::Vector3d::UnitZ();
  // The thesis' construction by default; both are exact to ~1 um on the test crawl.
  RollUpdate roll_update = RollUpdate::kContactArc;
  // Rotations whose contact points are closer than this angle (rad) are treated as no roll
  // (avoids normalising a vanishing great-circle normal). 1e-12 rad moves a 1 cm foot 1e-14 m.
  double min_roll_angle = 1e-12;

  // The fields for datasets/options_io.h (YAML, --set, the options record).
  template <typename Visitor>
  void VisitFields(Visitor& v) {
    v.Enum("support_rule", support_rule,
           {{"stance_at_both_ticks", SupportRule::kStanceAtBothTicks},
            {"stance_at_previous_tick", SupportRule::kStanceAtPreviousTick}},
           "which feet support the body over a tick");
    v.Enum("ground_normal", ground_normal,
           {{"fit_at_initialization", GroundNormal::kFitAtInitialization}, {"given", GroundNormal::kGiven}},
           "ground normal source");
    v.Field("ground_normal_w", ground_normal_w, "given ground normal in W");
    v.Enum("roll_update", roll_update,
           {{"contact_arc", RollUpdate::kContactArc},
            {"incremental_rotation", RollUpdate::kIncrementalRotation}},
           "how a rolled foot moves its centre");
    v.Field("min_roll_angle", min_roll_angle, "smallest roll angle applied [rad]");
  }

  bool IsValid(std::string* error) const;
};

class RollingContactOdometry : public LegOdometry {
 public:
  // Throws std::invalid_argument if the options are invalid or the robot has not 4 legs.
  RollingContactOdometry(const RobotModel& robot, const RollingContactOdometryOptions& options = {});

  const char* name() const override { return "rolling_contact"; }
  // kTooFewStanceFeet (and not initialised) when the normal must be fitted and fewer than
  // three feet are in stance; kDegenerate if the fit fails.
  LegOdometryStatus Initialize(int64_t t_ns, const Rigid3d& T_w_b, const Eigen::VectorXd& q,
                               const FootFlags& stance) override;
  // Needs input.has_orientation. With no support foot the orientation is taken from the
  // input and the position held (kTooFewStanceFeet).
  LegOdometryStatus Update(const LegOdometryInput& input) override;
  const LegOdometryState& state() const override { return state_; }
  const Eigen::Vector3d& ground_normal_w() const { return n_w_; }
  const RollingContactOdometryOptions& options() const { return options_; }

 private:
  LegOdometryStatus Fail(LegOdometryStatus status, std::string message);
  // Displacement of a foot centre rolling from orientation R0 to R1 (both R_w_f).
  Eigen::Vector3d RollDisplacement(const Eigen::Matrix3d& R_w_f0, const Eigen::Matrix3d& R_w_f1,
                                   double radius) const;

  RobotModel robot_;
  RollingContactOdometryOptions options_;
  LegOdometryState state_;
  Eigen::Vector3d n_w_ = Eigen::Vector3d::UnitZ();
  std::array<Eigen::Matrix3d, kOdometryLegs> R_w_f_;  // foot orientations at the last tick
  bool initialized_ = false;
};

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_ODOMETRY_ROLLING_CONTACT_ODOMETRY_H_
