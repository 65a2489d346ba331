#include "estimation/odometry/contact_detection.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "kinematics/leg_kinematics.h"

namespace freedog {
namespace {

double Clamp(double x, double limit) { return std::max(-limit, std::min(limit, x)); }
double Logit(double p) { return std::log(p / (1.0 - p)); }

bool Positive(double x) { return x > 0.0 && std::isfinite(x); }
bool Probability(double p) { return p > 0.0 && p < 1.0; }

}  // namespace

bool ContactDetectorOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (!std::isfinite(force_on_n) || !std::isfinite(force_off_n) || force_off_n > force_on_n) {
    return fail("force thresholds must be finite with force_off_n <= force_on_n");
  }
  if (!(baseline_rate > 0.0 && baseline_rate <= 1.0)) return fail("baseline_rate must be in (0, 1]");
  if (!(height_roughness_rate >= 0.0 && height_roughness_rate <= 1.0)) {
    return fail("height_roughness_rate must be in [0, 1]");
  }
  if (!(baseline_min_height_m >= 0.0) || !(max_baseline_abs_n > 0.0)) {
    return fail("baseline_min_height_m must be >= 0 and max_baseline_abs_n > 0");
  }
  if (!std::isfinite(initial_baseline_n) || !std::isfinite(force_mid_n) || !std::isfinite(height_mid_m) ||
      !std::isfinite(speed_mid_mps)) {
    return fail("mid points must be finite");
  }
  if (!Positive(force_scale_n) || !Positive(height_scale_m) || !Positive(speed_scale_mps)) {
    return fail("scales must be finite and > 0");
  }
  if (!(force_weight >= 0.0) || !(height_weight >= 0.0) || !(speed_weight >= 0.0) ||
      !(schedule_weight >= 0.0)) {
    return fail("weights must be >= 0");
  }
  if (!Probability(schedule_confidence) || !Probability(prior_probability)) {
    return fail("schedule_confidence and prior_probability must be in (0, 1)");
  }
  if (!Positive(max_evidence_logodds)) return fail("max_evidence_logodds must be > 0");
  if (!Probability(probability_on) || !Probability(probability_off) || probability_off > probability_on) {
    return fail("probability thresholds must be in (0, 1) with probability_off <= probability_on");
  }
  return true;
}

ContactDetector::ContactDetector(const ContactDetectorOptions& options) : options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument("ContactDetector: " + error);
  Reset();
}

void ContactDetector::Reset() {
  estimate_ = ContactEstimate();
  estimate_.baseline_n.fill(options_.initial_baseline_n);
  estimate_.probability.fill(options_.prior_probability);
}

void ContactDetector::SetContact(const FootFlags& contact) {
  estimate_.contact = contact;
  estimate_.force_contact = contact;
}

const ContactEstimate& ContactDetector::Update(const ContactEvidence& evidence) {
  const ContactDetectorOptions& o = options_;
  // Roughness within the cue's own scale is what that scale is for (on flat ground the legs'
  // kinematic error, 1-1.4 mm on walk_straight): only the excess widens it.
  const double height_scale =
      std::sqrt(std::max(o.height_scale_m * o.height_scale_m, estimate_.ground_roughness_sq_m2));
  for (int i = 0; i < kOdometryLegs; ++i) {
    const FootContactEvidence& e = evidence[i];
    double logodds = Logit(o.prior_probability);
    if (std::isfinite(e.force_n)) {
      const double f = e.force_n - estimate_.baseline_n[i];
      estimate_.force_compensated_n[i] = f;
      if (estimate_.force_contact[i]) {
        if (f < o.force_off_n) estimate_.force_contact[i] = false;
      } else if (f > o.force_on_n) {
        estimate_.force_contact[i] = true;
      }
      logodds += o.force_weight * Clamp((f - o.force_mid_n) / o.force_scale_n, o.max_evidence_logodds);
    }
    if (std::isfinite(e.height_m)) {
      logodds +=
          o.height_weight * Clamp(-(e.height_m - o.height_mid_m) / height_scale, o.max_evidence_logodds);
      // The roughness learns from feet the force alone puts on the ground, so that the
      // height cue it widens never decides what it learns from.
      if (std::isfinite(e.force_n) && estimate_.force_contact[i]) {
        estimate_.ground_roughness_sq_m2 +=
            o.height_roughness_rate * (e.height_m * e.height_m - estimate_.ground_roughness_sq_m2);
      }
    }
    if (std::isfinite(e.speed_mps)) {
      logodds += o.speed_weight *
                 Clamp(-(e.speed_mps - o.speed_mid_mps) / o.speed_scale_mps, o.max_evidence_logodds);
    }
    if (e.schedule >= 0) {
      const double l = Logit(o.schedule_confidence);
      logodds += o.schedule_weight * (e.schedule > 0 ? l : -l);
    }
    const double p = 1.0 / (1.0 + std::exp(-logodds));
    estimate_.probability[i] = p;
    if (estimate_.contact[i]) {
      if (p < o.probability_off) estimate_.contact[i] = false;
    } else if (p > o.probability_on) {
      estimate_.contact[i] = true;
    }
    // Drift compensation: a foot in flight reads the sensor offset. Updated after the
    // decision so that a touchdown sample is never absorbed into the baseline.
    const bool airborne_by_kinematics = !std::isfinite(e.height_m) || e.height_m > o.baseline_min_height_m;
    if (std::isfinite(e.force_n) && !estimate_.contact[i] && airborne_by_kinematics) {
      estimate_.baseline_n[i] += o.baseline_rate * (e.force_n - estimate_.baseline_n[i]);
      estimate_.baseline_n[i] = Clamp(estimate_.baseline_n[i], o.max_baseline_abs_n);
    }
  }
  return estimate_;
}

ContactEvidence KinematicContactEvidence(const RobotModel& robot, const Rigid3d& T_w_b_prev,
                                         const Eigen::VectorXd& q_prev, const Rigid3d& T_w_b,
                                         const Eigen::VectorXd& q, double dt,
                                         const GroundPlane& stance_centre_plane) {
  ContactEvidence evidence;
  if (q.size() != robot.num_joints() || q_prev.size() != robot.num_joints() || !q.allFinite() ||
      !q_prev.allFinite() || !(dt > 0.0)) {
    return evidence;  // all cues missing
  }
  const std::vector<Eigen::Vector3d> p_b_f = FootPositions<double>(robot, q);
  const std::vector<Eigen::Vector3d> p_b_f_prev = FootPositions<double>(robot, q_prev);
  for (int i = 0; i < kOdometryLegs && i < robot.num_legs(); ++i) {
    const Eigen::Vector3d p_w = T_w_b * p_b_f[i];
    evidence[i].height_m = stance_centre_plane.SignedDistance(p_w);
    evidence[i].speed_mps = (p_w - T_w_b_prev * p_b_f_prev[i]).norm() / dt;
  }
  return evidence;
}

ContactEvidence RelativeContactEvidence(const RobotModel& robot, const Eigen::Quaterniond& q_w_b_prev,
                                        const Eigen::VectorXd& q_prev, const Eigen::Quaterniond& q_w_b,
                                        const Eigen::VectorXd& q, double dt,
                                        const FootFlags& reference_feet) {
  ContactEvidence evidence;
  if (q.size() != robot.num_joints() || q_prev.size() != robot.num_joints() || !q.allFinite() ||
      !q_prev.allFinite() || !(dt > 0.0) || !q_w_b.coeffs().allFinite() || !q_w_b_prev.coeffs().allFinite()) {
    return evidence;  // all cues missing
  }
  const int legs = std::min(kOdometryLegs, robot.num_legs());
  const std::vector<Eigen::Vector3d> p_b_f = FootPositions<double>(robot, q);
  const std::vector<Eigen::Vector3d> p_b_f_prev = FootPositions<double>(robot, q_prev);
  const Eigen::Matrix3d R = q_w_b.normalized().toRotationMatrix();
  const Eigen::Matrix3d R_prev = q_w_b_prev.normalized().toRotationMatrix();
  // Foot centres relative to the body origin in world axes, and their motion over dt.
  std::vector<Eigen::Vector3d> p(legs), dp(legs);
  for (int i = 0; i < legs; ++i) {
    p[i] = R * p_b_f[i];
    dp[i] = p[i] - R_prev * p_b_f_prev[i];
  }
  for (int i = 0; i < legs; ++i) {
    int count = 0;
    double z = 0.0;
    Eigen::Vector3d motion = Eigen::Vector3d::Zero();
    for (int j = 0; j < legs; ++j) {
      if (j == i || !reference_feet[j]) continue;
      ++count;
      z += p[j].z();
      motion += dp[j];
    }
    if (count == 0) continue;
    evidence[i].height_m = p[i].z() - z / count;
    evidence[i].speed_mps = (dp[i] - motion / count).norm() / dt;
  }
  return evidence;
}

}  // namespace freedog
