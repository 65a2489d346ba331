#include "datasets/sim/robot_variation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "datasets/random_stream.h"
#include "datasets/sim/joint_encoder_model.h"

namespace freedog {

bool RobotVariationOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& what) {
    if (error) *error = "RobotVariationOptions: " + what;
    return false;
  };
  auto spread = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!std::isfinite(scale) || scale < 0.0 || scale > 3.0)
    return fail("scale (physics.variation) must be in [0, 3]");
  if (!spread(link_offset_m) || !spread(foot_radius_m) || !spread(mass_fraction) ||
      !spread(payload_offset_m) || !spread(encoder_zero_offset_rad) || !spread(friction_fraction) ||
      !spread(foot_friction_fraction) || !spread(initial_position_m) || !spread(initial_yaw_rad))
    return fail("every spread must be finite and >= 0");
  // Masses and friction coefficients must stay positive at any scale allowed.
  if (scale * mass_fraction >= 1.0) return fail("scale * mass_fraction must be < 1");
  if (scale * friction_fraction >= 1.0 || scale * foot_friction_fraction >= 1.0)
    return fail("scale * friction_fraction and scale * foot_friction_fraction must be < 1");
  if (!spread(backlash_min_rad) || !std::isfinite(backlash_max_rad) || backlash_max_rad < backlash_min_rad)
    return fail("backlash_min_rad must be >= 0 and backlash_max_rad >= backlash_min_rad");
  return true;
}

Eigen::VectorXd RobotVariation::VariedBacklash(const Eigen::VectorXd& encoder_backlash_rad,
                                               double nominal_rad) const {
  if (encoder_backlash_rad.size() != backlash_draw_rad.size())
    throw std::invalid_argument("RobotVariation::VariedBacklash: one width per joint expected");
  // The drawn range is stated for the encoder options' default width.
  const double reference_rad = JointEncoderOptions().backlash_rad;
  Eigen::VectorXd b(encoder_backlash_rad.size());
  for (Eigen::Index j = 0; j < b.size(); ++j) {
    const double varied = backlash_draw_rad[j] * (nominal_rad / reference_rad);
    // Written as e + s (v - e) so that s = 0 returns the encoder's width bit for bit.
    b[j] = std::max(0.0, encoder_backlash_rad[j] + scale * (varied - encoder_backlash_rad[j]));
  }
  return b;
}

void RobotVariation::AddToTruth(Calibration* truth) const {
  for (int j = 0; j < robot.num_joints(); ++j)
    truth->noise["encoder_zero_offset_" + robot.joint_names()[j]] = encoder_zero_offset_rad[j];
  for (int f = 0; f < robot.num_legs(); ++f)
    truth->noise["foot_friction_" + robot.foot_names()[f]] = physics.foot_friction[f];
  truth->noise["ground_friction"] = physics.friction;
}

RobotVariation DrawRobotVariation(const RobotModel& nominal, const MjcfOptions& physics,
                                  const RobotVariationOptions& options, uint64_t seed) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  RandomStream rng(seed, "robot_variation");
  const double s = options.scale;
  // Uniform in +-spread * scale; always one draw, whatever the spread. "+ 0.0" turns the -0 of
  // a zero spread into 0, so that the nominal robot writes no "-0" anywhere.
  auto symmetric = [&](double spread) { return rng.Uniform(-1.0, 1.0) * (spread * s) + 0.0; };

  RobotVariation v;
  v.scale = s;
  std::vector<LegModel> legs = nominal.legs();
  for (LegModel& leg : legs) {
    for (JointModel& joint : leg.joints) {
      for (int i = 0; i < 3; ++i) joint.T_parent_joint.t[i] += symmetric(options.link_offset_m);
    }
    for (int i = 0; i < 3; ++i) leg.T_lower_foot.t[i] += symmetric(options.link_offset_m);
    leg.foot_radius += symmetric(options.foot_radius_m);
    if (!(leg.foot_radius > 0.0)) {
      throw RobotModelError("DrawRobotVariation: leg " + leg.name + " drew a foot radius of " +
                            std::to_string(leg.foot_radius) + " m");
    }
  }
  std::vector<LinkInertia> links = nominal.link_inertias();
  for (LinkInertia& link : links) {
    const double factor = 1.0 + symmetric(options.mass_fraction);
    link.mass *= factor;
    link.inertia *= factor;
  }
  Eigen::Vector3d payload_b;
  for (int i = 0; i < 3; ++i) payload_b[i] = symmetric(options.payload_offset_m);
  for (LinkInertia& link : links) {
    if (link.name == "body" || link.mass <= 0.0) continue;
    Rigid3d T_b_link;
    try {
      T_b_link = nominal.FixedLinkPose(link.name);
    } catch (const RobotModelError&) {
      continue;  // a leg link
    }
    link.com += T_b_link.Rotation().transpose() * payload_b;
  }
  // At scale 0 this is the nominal robot and keeps its name (BuildMjcf writes it into the
  // model), so that the MuJoCo model is the nominal one to the byte.
  char source[64];
  std::snprintf(source, sizeof(source), " varied (seed %llu, scale %g)",
                static_cast<unsigned long long>(seed), s);
  v.robot = nominal.WithParameters(legs, links, s == 0.0 ? nominal.source() : nominal.source() + source);

  const int num_joints = nominal.num_joints();
  v.encoder_zero_offset_rad.resize(num_joints);
  for (int j = 0; j < num_joints; ++j)
    v.encoder_zero_offset_rad[j] = symmetric(options.encoder_zero_offset_rad);
  v.backlash_draw_rad.resize(num_joints);
  for (int j = 0; j < num_joints; ++j)
    v.backlash_draw_rad[j] = rng.Uniform(options.backlash_min_rad, options.backlash_max_rad);

  v.physics = physics;
  v.physics.friction = physics.friction * (1.0 + symmetric(options.friction_fraction));
  v.physics.foot_friction.clear();
  for (int f = 0; f < nominal.num_legs(); ++f)
    v.physics.foot_friction.push_back(v.physics.friction * (1.0 + symmetric(options.foot_friction_fraction)));

  v.initial_offset_m.x() = symmetric(options.initial_position_m);
  v.initial_offset_m.y() = symmetric(options.initial_position_m);
  v.initial_yaw_rad = symmetric(options.initial_yaw_rad);
  return v;
}

}  // namespace freedog
