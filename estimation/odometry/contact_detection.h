// Foot contact detection from three independent cues, fused into a contact probability.
//
//  (a) Foot force (§1.2: single-axis, drifting and very noisy). The drift is removed by a
//      baseline that is updated only while the foot is believed to be in flight (a foot in
//      the air reads its offset), then the compensated force goes through hysteresis
//      thresholds (force-only decision) and a logistic evidence term.
//  (b) Kinematics: height of the foot centre above the plane of the stance foot centres
//      (i.e. of the sphere bottom above the ground) and the foot speed in W; a stance foot is
//      low and (nearly) still.
//  (c) The gait schedule, when the controller's plan is known.
// Fusion is naive Bayes in log-odds: each available cue adds
//     w_c * clamp((x - mid_c) / scale_c, +-max_evidence_logodds)
// (sign chosen so that contact-like values are positive; the schedule adds
// +-w_s logit(schedule_confidence)) to the prior's log-odds; p = sigmoid(sum). Missing cues
// (NaN, schedule < 0) add nothing. The fused decision has hysteresis too: contact starts when
// p > probability_on and ends when p < probability_off, so noise near the threshold does not
// chatter.
#ifndef FREEDOG_ESTIMATION_ODOMETRY_CONTACT_DETECTION_H_
#define FREEDOG_ESTIMATION_ODOMETRY_CONTACT_DETECTION_H_

#include <array>
#include <limits>
#include <string>

#include <Eigen/Core>

#include "estimation/odometry/leg_odometry.h"
#include "kinematics/ground_plane.h"
#include "kinematics/rigid_transform.h"
#include "kinematics/robot_model.h"

namespace freedog {

struct ContactDetectorOptions {
  // --- (a) force ---
  // Force-only hysteresis on the compensated force (N). A LittleDog stance foot carries
  // ~9 N (2.75 kg on three feet); 3 N / 1.5 N sit well above sensor noise of ~1 N.
  double force_on_n = 3.0;
  double force_off_n = 1.5;
  // Baseline update rate per tick while in flight (first-order, 0.05 -> 20 ticks = 0.2 s at
  // 100 Hz): fast enough to re-learn the offset during each ~0.6 s swing, slow enough to
  // average the noise.
  double baseline_rate = 0.05;
  // Baseline before any flight sample has been seen (N).
  double initial_baseline_n = 0.0;
  // The baseline learns only from samples the kinematics also place in the air (foot
  // centre at least this high above the stance plane, m) when the height cue is available:
  // a crawl unloads a stance foot almost completely before lifting it, and a baseline that
  // learned such a foot's load would never see it touch down again.
  double baseline_min_height_m = 0.008;
  // Largest sensor offset the baseline may take (N): the drift of a foot-force sensor, not
  // the weight of the robot (about 9 N per stance foot).
  double max_baseline_abs_n = 4.0;
  // Logistic evidence of the compensated force: mid and scale (N).
  double force_mid_n = 2.0;
  double force_scale_n = 1.0;
  double force_weight = 1.0;
  // --- (b) kinematics ---
  // Foot height above the stance-centre plane (m): contact below ~4 mm.
  double height_mid_m = 0.004;
  double height_scale_m = 0.002;
  double height_weight = 2.0;
  // Rough ground: the height cue compares a foot with the other stance feet, so on bumps a
  // stance foot sits centimetres above or below them and the cue calls it airborne (contact
  // recall 0.59 on walk_rough's +-1.5 cm). The detector learns the ground's roughness as the
  // mean square height of feet the force alone places in stance, a running mean at this rate
  // per such foot and tick (0.005: about 2 s of a crawl), and uses it as the height scale
  // where it exceeds height_scale_m (walk_rough: 4-18 mm). On flat ground the learned
  // roughness is the legs' own kinematic error (1-1.4 mm), within height_scale_m, and the
  // cue is unchanged. 0 turns the learning off.
  double height_roughness_rate = 0.005;
  // Foot-centre speed in W (m/s): stance feet roll at < 1 cm/s, swing feet move at ~0.1 m/s.
  double speed_mid_mps = 0.04;
  double speed_scale_mps = 0.015;
  double speed_weight = 0.5;
  // --- (c) schedule ---
  // How much the plan is trusted: logit(0.9) = 2.2 log-odds.
  double schedule_confidence = 0.9;
  double schedule_weight = 1.0;
  // --- fusion ---
  double prior_probability = 0.5;
  double max_evidence_logodds = 8.0;  // per cue, so that no single outlier decides alone
  double probability_on = 0.7;
  double probability_off = 0.3;

  // The fields for datasets/options_io.h (YAML, --set, the options record).
  template <typename Visitor>
  void VisitFields(Visitor& v) {
    v.Field("force_on_n", force_on_n, "force above the baseline that means contact [N]");
    v.Field("force_off_n", force_off_n, "force above the baseline that means no contact [N]");
    v.Field("baseline_rate", baseline_rate, "baseline tracking rate per tick while in flight");
    v.Field("initial_baseline_n", initial_baseline_n, "[N]");
    v.Field("baseline_min_height_m", baseline_min_height_m,
            "foot height above which the baseline is tracked [m]");
    v.Field("max_baseline_abs_n", max_baseline_abs_n, "largest baseline magnitude [N]");
    v.Field("force_mid_n", force_mid_n, "force cue midpoint [N]");
    v.Field("force_scale_n", force_scale_n, "force cue scale [N]");
    v.Field("force_weight", force_weight, "force cue weight");
    v.Field("height_mid_m", height_mid_m, "height cue midpoint [m]");
    v.Field("height_scale_m", height_scale_m, "height cue scale [m]");
    v.Field("height_weight", height_weight, "height cue weight");
    v.Field("height_roughness_rate", height_roughness_rate,
            "learning rate of the ground roughness that widens the height scale (0: off)");
    v.Field("speed_mid_mps", speed_mid_mps, "speed cue midpoint [m/s]");
    v.Field("speed_scale_mps", speed_scale_mps, "speed cue scale [m/s]");
    v.Field("speed_weight", speed_weight, "speed cue weight");
    v.Field("schedule_confidence", schedule_confidence, "trust in the gait schedule");
    v.Field("schedule_weight", schedule_weight, "schedule cue weight");
    v.Field("prior_probability", prior_probability, "contact prior");
    v.Field("max_evidence_logodds", max_evidence_logodds, "clamp of each cue's log-odds");
    v.Field("probability_on", probability_on, "probability above which a foot is in stance");
    v.Field("probability_off", probability_off, "probability below which a foot is in flight");
  }

  bool IsValid(std::string* error) const;
};

// Evidence for one foot at one tick; NaN (or schedule < 0) = not available.
struct FootContactEvidence {
  double force_n = std::numeric_limits<double>::quiet_NaN();    // raw sensor reading
  double height_m = std::numeric_limits<double>::quiet_NaN();   // foot centre above the stance plane
  double speed_mps = std::numeric_limits<double>::quiet_NaN();  // foot centre speed in W
  int schedule = -1;                                            // 1 stance, 0 swing, -1 unknown
};

using ContactEvidence = std::array<FootContactEvidence, kOdometryLegs>;

struct ContactEstimate {
  FootFlags contact{};                                      // fused decision (with hysteresis)
  std::array<double, kOdometryLegs> probability{};          // fused contact probability
  FootFlags force_contact{};                                // force-only decision (with hysteresis)
  std::array<double, kOdometryLegs> force_compensated_n{};  // force minus baseline
  std::array<double, kOdometryLegs> baseline_n{};
  // Mean square height of force-detected stance feet relative to the other stance feet [m^2]
  // (height_roughness_rate).
  double ground_roughness_sq_m2 = 0.0;
};

class ContactDetector {
 public:
  // Throws std::invalid_argument for invalid options.
  explicit ContactDetector(const ContactDetectorOptions& options = {});
  void Reset();
  // Starting decision (e.g. all feet down at start-up); the baseline is kept.
  void SetContact(const FootFlags& contact);
  const ContactEstimate& Update(const ContactEvidence& evidence);
  const ContactEstimate& estimate() const { return estimate_; }
  const ContactDetectorOptions& options() const { return options_; }

 private:
  ContactDetectorOptions options_;
  ContactEstimate estimate_;
};

// Kinematic cues (b) for all feet from two consecutive body poses and joint vectors:
// height of each foot centre above `stance_centre_plane` (the plane through the stance foot
// centres, e.g. FitGroundPlane at start-up) and the foot-centre speed in W over dt (> 0).
ContactEvidence KinematicContactEvidence(const RobotModel& robot, const Rigid3d& T_w_b_prev,
                                         const Eigen::VectorXd& q_prev, const Rigid3d& T_w_b,
                                         const Eigen::VectorXd& q, double dt,
                                         const GroundPlane& stance_centre_plane);

// Kinematic cues (b) that need no position estimate: each foot compared with the feet that
// were in stance at the previous tick (`reference_feet`, the foot itself excluded), in a
// gravity-aligned frame given by the body orientation R_w_b (an IMU's roll and pitch are
// enough; yaw does not matter). Height is the foot centre's height above the mean of the
// reference feet; speed is the foot's motion relative to the body minus the reference feet's
// mean motion relative to the body (stance feet all move with the body's velocity reversed,
// a swing foot does not), over dt (> 0). A drifting odometry pose does not bias these cues
// as it does KinematicContactEvidence's. Feet without a reference get NaN cues.
ContactEvidence RelativeContactEvidence(const RobotModel& robot, const Eigen::Quaterniond& q_w_b_prev,
                                        const Eigen::VectorXd& q_prev, const Eigen::Quaterniond& q_w_b,
                                        const Eigen::VectorXd& q, double dt, const FootFlags& reference_feet);

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_ODOMETRY_CONTACT_DETECTION_H_
