// Leg-kinematics residual: a stance foot's sphere centre, seen from the body through the
// measured joint angles, must sit at its foothold (§4.1's fixed-foot assumption, made a soft
// constraint so that slip and encoder errors are weighed instead of trusted):
//
//   r = L^T ( R_w_b^T (p_w_f + d_roll - p_w_b) - FK(q) ),
//
// with p_w_f the foothold block (foot-sphere centre at touchdown, W), d_roll the centre's
// displacement by rolling since touchdown (§4.2; zero for a point foot), FK(q) the foot
// centre in B, and L L^T = Sigma^-1 the information of the measurement in B:
//
//   Sigma = J(q) Sigma_q J(q)^T + sigma_foot^2 I,
//   Sigma_q = diag(sigma_resolution^2 + sigma_backlash^2) per joint,
//
// where an encoder of resolution s quantises uniformly (variance s^2/12) and a backlash
// deadband b hides the output-side angle anywhere within the band (variance b^2/12); J is
// the leg Jacobian d p_b_f / d q. sigma_foot covers what the rigid model ignores: the foot
// creeping within its contact patch and the rubber's compliance.
#ifndef FREEDOG_ESTIMATION_LEG_KINEMATICS_FACTOR_H_
#define FREEDOG_ESTIMATION_LEG_KINEMATICS_FACTOR_H_

#include <string>

#include <ceres/cost_function.h>
#include <Eigen/Core>

#include "datasets/calibration.h"
#include "estimation/odometry/backlash_compensation.h"
#include "kinematics/robot_model.h"

namespace freedog {

struct LegNoiseOptions {
  // Encoder quantisation step seen at the joint [rad]: a motor-side encoder through the
  // gearbox resolves far below a milliradian.
  double encoder_resolution_rad = 1e-4;
  // Gear backlash deadband [rad]: docs/littledog.md, "up to several degrees" (§4.1.2 2b); 2 deg.
  double backlash_rad = 0.035;
  // Foot-centre motion the kinematic model does not explain [m], per axis: the foot creeping
  // within its contact patch and the rubber's compliance. The simulated crawl moves a stance
  // foot centre by 1.7 mm on average and up to 12 mm; 4 mm covers the bulk of that, and it
  // keeps the legs from outweighing the IMU's attitude in yaw (with 2 mm the 10-minute walk
  // drifted 15 degrees, with 4 mm 5).
  double foot_sigma_m = 0.004;
  // Backlash compensation (§4.5's proposal: "variable angle offsets depending on the
  // estimated direction and magnitude of force on the leg"). The encoders sit on the motor
  // side, so q_motor = q_link + s b/2 with s the sign of the actuator torque. For a stance
  // leg that torque balances the ground reaction, tau = -J^T F_b; where |tau| exceeds
  // backlash_torque_nm the flank is known and q_link = q_motor - s b/2, leaving only the
  // joint-to-joint spread of b (uniform within +-backlash_spread b/2). Elsewhere the full
  // deadband stays in the covariance. The static load ignores the horizontal forces that
  // accelerate the body: in the trot (~1 m/s^2, two feet, ~0.1 m levers) they shift joint
  // torques by ~0.15 N m, so only torques above 0.2 N m are trusted for the flank.
  // When the dataset reports the actuator torques (joints.csv tau_ columns, the motor
  // current the controller sees) their sign decides the flank directly; it is trusted above
  // measured_torque_nm (3 sigma of the simulator's 0.02 N m torque noise).
  bool backlash_compensation = true;
  double backlash_torque_nm = 0.2;
  double measured_torque_nm = 0.06;
  // > 0: weigh the flank by its probability given torques of this noise [N m] instead of
  // thresholding (estimation/odometry/backlash_compensation.h). Off: on seeds 0-2 it helped the walk
  // (0.3/0.9/0.5 -> 0.1/0.6/0.4 cm) but hurt the trot (1.5/0.6/1.7 -> 5.0/3.0/2.9 cm), whose
  // near-zero torques sit inside the gear's hysteresis where the sign says little.
  double torque_sigma_nm = 0.0;
  double backlash_spread = 0.3;

  // The fields for datasets/options_io.h (YAML, --set, the options record).
  template <typename Visitor>
  void VisitFields(Visitor& v) {
    v.Field("encoder_resolution_rad", encoder_resolution_rad,
            "encoder step at the joint [rad] (calibration.yaml wins)");
    v.Field("backlash_rad", backlash_rad, "gear backlash deadband [rad] (calibration.yaml wins)");
    v.Field("foot_sigma_m", foot_sigma_m, "unmodelled foot-centre motion per axis [m]");
    v.Field("backlash_compensation", backlash_compensation,
            "take the backlash out where the torques say which flank carries");
    v.Field("backlash_torque_nm", backlash_torque_nm,
            "static-load torque above which the flank is trusted [N m]");
    v.Field("measured_torque_nm", measured_torque_nm,
            "reported torque above which the flank is trusted [N m]");
    v.Field("torque_sigma_nm", torque_sigma_nm,
            "> 0: weigh the flank by its probability under this torque noise [N m]");
    v.Field("backlash_spread", backlash_spread, "joint-to-joint spread of the backlash (fraction)");
  }

  bool IsValid(std::string* error) const;
  // The gear model these figures describe (width, spread, quantisation; torque_sigma_nm).
  BacklashModel Gears() const;
  // Takes encoder_resolution and encoder_backlash from calibration.noise when present.
  // `defaults` supplies everything calibration.yaml does not state.
  static LegNoiseOptions FromCalibration(const Calibration& calibration, const LegNoiseOptions& defaults);
};

struct LegKinematicsMeasurement {
  Eigen::Vector3d q_link = Eigen::Vector3d::Zero();                // the angles FK saw (backlash removed)
  Eigen::Vector3d p_b_f = Eigen::Vector3d::Zero();                 // FK(q), foot centre in B
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();        // Sigma above
  Eigen::Matrix3d sqrt_information = Eigen::Matrix3d::Identity();  // L^T, L L^T = Sigma^-1
};

// FK and covariance of leg `leg` at its three measured joint angles q_leg. With
// noise.backlash_compensation the backlash offset is removed first, its flank taken from the
// measured actuator torques tau_leg when given, else from ground_force_b (the ground's force
// on the foot, in B; e.g. the foot's share of the weight) through -J^T F.
LegKinematicsMeasurement MakeLegKinematicsMeasurement(const LegModel& leg, const Eigen::Vector3d& q_leg,
                                                      const LegNoiseOptions& noise,
                                                      const Eigen::Vector3d* ground_force_b = nullptr,
                                                      const Eigen::Vector3d* tau_leg = nullptr);

// FK and covariance at link-side angles already freed of the backlash (e.g. by a
// BacklashFlankTracker), with their per-joint variances [rad^2].
LegKinematicsMeasurement MakeLegKinematicsMeasurementFromLink(const LegModel& leg,
                                                              const Eigen::Vector3d& q_link,
                                                              const Eigen::Vector3d& joint_variance,
                                                              double foot_sigma_m);

// A new cost function over [pose (7), foothold (3)] with 3 residuals (state_blocks.h).
// d_roll_w: rolling displacement of the centre since touchdown, in W.
ceres::CostFunction* MakeLegKinematicsFactor(const LegKinematicsMeasurement& measurement,
                                             const Eigen::Vector3d& d_roll_w = Eigen::Vector3d::Zero());

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_LEG_KINEMATICS_FACTOR_H_
