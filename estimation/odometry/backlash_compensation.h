// Gear-backlash compensation of motor-side joint encoders (thesis §4.1.2 2b; §4.5 proposes
// "variable angle offsets depending on the estimated direction and magnitude of force on the
// leg").
//
// An encoder on the motor side reads q_motor = q_link + s b/2, where b is the deadband width
// and s the sign of the actuator torque: a loaded gear rests on the flank the motor pushes.
// Where the torque is known to exceed a threshold the flank is known and the link angle is
// q_motor - s b/2, uncertain only by the joint-to-joint spread of b; elsewhere the reading
// stays, with the whole deadband as its uncertainty.
#ifndef FREEDOG_ESTIMATION_ODOMETRY_BACKLASH_COMPENSATION_H_
#define FREEDOG_ESTIMATION_ODOMETRY_BACKLASH_COMPENSATION_H_

#include <Eigen/Core>

namespace freedog {

struct BacklashModel {
  double backlash_rad = 0.035;   // nominal deadband width b [rad]
  double spread = 0.3;           // joint-to-joint variation of b, as a fraction (uniform)
  double resolution_rad = 1e-4;  // encoder quantisation at the joint [rad]
  // Noise of the measured torques [N m]. When > 0 the flank is weighed instead of decided:
  // with s = +-1 and tau ~ N(tau_true, sigma^2), E[s] = erf(tau / (sigma sqrt 2)) and the
  // reading is corrected by E[s] b/2 with the leftover (b/2)^2 (1 - E[s]^2) as variance.
  // A hard threshold instead toggles the correction by b/2 whenever a noisy torque crosses
  // it, which an odometry integrating increments takes for motion.
  double torque_sigma_nm = 0.0;
};

struct CompensatedJoints {
  Eigen::VectorXd q;         // link-side angles (readings where the flank is unknown)
  Eigen::VectorXd variance;  // per joint [rad^2]: quantisation plus the remaining backlash
  int compensated = 0;       // joints whose flank was known
};

// Readings q_motor and actuator torques tau (same order; a NaN torque counts as unknown).
// With model.torque_sigma_nm > 0 the correction is the expectation above; otherwise |tau|
// must exceed torque_threshold_nm for its sign to be trusted.
CompensatedJoints CompensateBacklash(const Eigen::VectorXd& q_motor, const Eigen::VectorXd& tau,
                                     const BacklashModel& model, double torque_threshold_nm);

// The same model with no torque information: every joint keeps its full deadband variance.
Eigen::VectorXd UncompensatedVariance(int joints, const BacklashModel& model);

// The part of a joint's reading step between two ticks that a gear-flank switch explains.
// A loaded gear moves to the flank its torque pushes, so a motor-side reading steps by +b
// when the actuator torque turns positive and by -b when it turns negative (§4.1.2 2b), on
// top of the joint's motion; a missed-count jump (§4.1.2 2a) has no such tie to the torque.
// A switch in the step's direction s needs s tau_before below the margin (the gear was not
// already held on that flank at the tick before the step) and s tau_after above -margin (it
// is pushed onto it at the tick after); with the margin at 3 sigma of the torque noise a
// switch whose torque crossed zero between the ticks is recognised however noisy the torque
// at the stamp. Returns s b for the nominal width b = model.backlash_rad, 0 when the
// torques rule a switch out or are unknown (NaN).
double FlankSwitchStep(double step, double tau_before, double tau_after, const BacklashModel& model,
                       double torque_margin_nm);

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_ODOMETRY_BACKLASH_COMPENSATION_H_
