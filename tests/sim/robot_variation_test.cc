#include "datasets/sim/robot_variation.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "datasets/sim/mjcf_builder.h"
#include "datasets/sim/sim_scenario_options.h"
#include "datasets/sim/simulation.h"
#include "kinematics/robot_model.h"
#include "kinematics/urdf_writer.h"

namespace freedog {
namespace {

const RobotModel& Nominal() {
  static const RobotModel robot = RobotModel::LittleDog();
  return robot;
}

RobotVariation Draw(uint64_t seed, double scale = 1.0) {
  RobotVariationOptions options;
  options.scale = scale;
  return DrawRobotVariation(Nominal(), MjcfOptions(), options, seed);
}

// What one drawn robot deviates by from the nominal one, quantity by quantity, each the
// uniform draw it was made from (so that every entry has a bound +-h).
struct Deviations {
  std::vector<double> link_offset_m, foot_radius_m, mass_fraction, payload_m, zero_offset_rad, backlash_rad,
      friction_fraction, foot_friction_fraction, initial_position_m, initial_yaw_rad;
};

void Collect(const RobotVariation& v, Deviations* d) {
  const RobotModel& nominal = Nominal();
  for (int l = 0; l < nominal.num_legs(); ++l) {
    const LegModel& a = nominal.leg(l);
    const LegModel& b = v.robot.leg(l);
    for (int k = 0; k < 3; ++k) {
      for (int i = 0; i < 3; ++i)
        d->link_offset_m.push_back(b.joints[k].T_parent_joint.t[i] - a.joints[k].T_parent_joint.t[i]);
      // Only translations vary.
      EXPECT_EQ(b.joints[k].T_parent_joint.q.coeffs(), a.joints[k].T_parent_joint.q.coeffs());
      EXPECT_EQ(b.joints[k].axis, a.joints[k].axis);
    }
    for (int i = 0; i < 3; ++i) d->link_offset_m.push_back(b.T_lower_foot.t[i] - a.T_lower_foot.t[i]);
    d->foot_radius_m.push_back(b.foot_radius - a.foot_radius);
  }
  double total = 0.0;
  std::vector<Eigen::Vector3d> payload;
  for (size_t i = 0; i < nominal.link_inertias().size(); ++i) {
    const LinkInertia& a = nominal.link_inertias()[i];
    const LinkInertia& b = v.robot.link_inertias()[i];
    const double factor = b.mass / a.mass;
    d->mass_fraction.push_back(factor - 1.0);
    // The inertia scales with the mass (same shape): relative 1e-15 (one rounding).
    EXPECT_LT((b.inertia - factor * a.inertia).norm(), 1e-15 * a.inertia.norm()) << a.name;
    total += b.mass;
    const std::vector<std::string> fixed = nominal.fixed_link_names();
    if (a.name != "body" && std::find(fixed.begin(), fixed.end(), a.name) != fixed.end()) {
      payload.push_back(nominal.FixedLinkPose(a.name).Rotation() * (b.com - a.com));
    } else {
      EXPECT_EQ(b.com, a.com) << a.name;
    }
  }
  EXPECT_NEAR(v.robot.total_mass(), total, 1e-15);
  // The boom and the camera move together (one offset, in the body frame): 1e-15 m of rounding.
  ASSERT_EQ(payload.size(), 2u);
  EXPECT_LT((payload[0] - payload[1]).norm(), 1e-15);
  for (int i = 0; i < 3; ++i) d->payload_m.push_back(payload[0][i]);
  for (int j = 0; j < nominal.num_joints(); ++j) d->zero_offset_rad.push_back(v.encoder_zero_offset_rad[j]);
  // At scale 1 the varied widths are the drawn ones, whatever the encoder model drew.
  const Eigen::VectorXd b = v.VariedBacklash(Eigen::VectorXd::Constant(nominal.num_joints(), 0.035), 0.035);
  for (int j = 0; j < nominal.num_joints(); ++j) d->backlash_rad.push_back(b[j]);
  d->friction_fraction.push_back(v.physics.friction / MjcfOptions().friction - 1.0);
  for (double mu : v.physics.foot_friction)
    d->foot_friction_fraction.push_back(mu / v.physics.friction - 1.0);
  d->initial_position_m.push_back(v.initial_offset_m.x());
  d->initial_position_m.push_back(v.initial_offset_m.y());
  EXPECT_EQ(v.initial_offset_m.z(), 0.0);
  d->initial_yaw_rad.push_back(v.initial_yaw_rad);
}

// Uniform on [lo, hi]: every sample inside (1e-15 of rounding slack), the mean and the
// standard deviation (hi - lo) / sqrt(12) as expected. Tolerances: 4.5 standard errors, the
// mean's (hi - lo) / sqrt(12 n) and the standard deviation's, for a uniform distribution
// sqrt((kurtosis - 1) / 4n) = 0.45 / sqrt(n) of it; n >= 400 below, so at most 10 %. The
// extremes come within 5 % of the range of each bound (a narrower distribution would not):
// the chance that n uniform samples all miss a 5 % end is 0.95^n < 1e-8.
void ExpectUniform(const std::string& what, const std::vector<double>& x, double lo, double hi) {
  const double n = static_cast<double>(x.size());
  ASSERT_GE(n, 400) << what;
  const double slack = 1e-15 * std::max(1.0, std::max(std::abs(lo), std::abs(hi)));
  double mean = 0.0;
  for (double v : x) mean += v / n;
  double var = 0.0;
  for (double v : x) var += (v - mean) * (v - mean) / (n - 1);
  const double sd_expected = (hi - lo) / std::sqrt(12.0);
  EXPECT_GE(*std::min_element(x.begin(), x.end()), lo - slack) << what;
  EXPECT_LE(*std::max_element(x.begin(), x.end()), hi + slack) << what;
  EXPECT_LT(*std::min_element(x.begin(), x.end()), lo + 0.05 * (hi - lo)) << what;
  EXPECT_GT(*std::max_element(x.begin(), x.end()), hi - 0.05 * (hi - lo)) << what;
  EXPECT_NEAR(mean, 0.5 * (lo + hi), 4.5 * sd_expected / std::sqrt(n)) << what;
  EXPECT_NEAR(std::sqrt(var), sd_expected, 4.5 * 0.45 / std::sqrt(n) * sd_expected) << what;
}

TEST(SimRobotVariation, DefaultsAreValidAndChecked) {
  std::string error;
  EXPECT_TRUE(RobotVariationOptions().IsValid(&error)) << error;
  RobotVariationOptions bad;
  bad.scale = -1.0;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("physics.variation"), std::string::npos) << error;
  bad = RobotVariationOptions();
  bad.backlash_max_rad = 0.01;
  EXPECT_FALSE(bad.IsValid(&error));
  bad = RobotVariationOptions();
  bad.friction_fraction = 0.5;
  bad.scale = 2.0;  // mu could reach 0
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_THROW(DrawRobotVariation(Nominal(), MjcfOptions(), bad, 0), std::invalid_argument);
}

// physics.variation=0 is the nominal robot to the byte: the same MuJoCo model text as from the
// description, no encoder zero offsets, the encoder model's own backlash, the planned start.
TEST(SimRobotVariation, ScaleZeroIsTheNominalRobotExactly) {
  const MjcfOptions physics;
  for (uint64_t seed : {0u, 1u, 12345u}) {
    RobotVariationOptions options;
    options.scale = 0.0;
    const RobotVariation v = DrawRobotVariation(Nominal(), physics, options, seed);
    EXPECT_EQ(BuildMjcf(v.robot, v.physics), BuildMjcf(Nominal(), physics)) << seed;
    EXPECT_EQ(WriteUrdf(v.robot), WriteUrdf(Nominal()));
    EXPECT_EQ(v.robot.total_mass(), Nominal().total_mass());
    EXPECT_TRUE(v.encoder_zero_offset_rad.isZero(0.0));
    const Eigen::VectorXd widths = Eigen::VectorXd::LinSpaced(12, 0.0245, 0.0455);
    EXPECT_EQ(v.VariedBacklash(widths, 0.035), widths);
    EXPECT_TRUE(v.initial_offset_m.isZero(0.0));
    EXPECT_EQ(v.initial_yaw_rad, 0.0);
    EXPECT_EQ(v.physics.friction, physics.friction);
    for (double mu : v.physics.foot_friction) EXPECT_EQ(mu, physics.friction);
  }
}

// 400 seeds: every drawn value within its documented bounds, spread as a uniform
// distribution of those bounds (ExpectUniform states the tolerances).
TEST(SimRobotVariation, DrawsStayInsideTheirBoundsWithTheirSpread) {
  Deviations d;
  for (uint64_t seed = 0; seed < 400; ++seed) Collect(Draw(seed), &d);
  const RobotVariationOptions o;
  ExpectUniform("link offset", d.link_offset_m, -o.link_offset_m, o.link_offset_m);
  ExpectUniform("foot radius", d.foot_radius_m, -o.foot_radius_m, o.foot_radius_m);
  ExpectUniform("mass", d.mass_fraction, -o.mass_fraction, o.mass_fraction);
  ExpectUniform("payload", d.payload_m, -o.payload_offset_m, o.payload_offset_m);
  ExpectUniform("encoder zero", d.zero_offset_rad, -o.encoder_zero_offset_rad, o.encoder_zero_offset_rad);
  ExpectUniform("backlash", d.backlash_rad, 0.02, 0.06);
  ExpectUniform("friction", d.friction_fraction, -o.friction_fraction, o.friction_fraction);
  ExpectUniform("foot friction", d.foot_friction_fraction, -o.foot_friction_fraction,
                o.foot_friction_fraction);
  ExpectUniform("start position", d.initial_position_m, -o.initial_position_m, o.initial_position_m);
  ExpectUniform("start yaw", d.initial_yaw_rad, -o.initial_yaw_rad, o.initial_yaw_rad);
  // The documented friction range: mu in [0.6, 1.0] for the run at the default 0.8.
  for (double f : d.friction_fraction) {
    EXPECT_GE(0.8 * (1.0 + f), 0.6 - 1e-12);
    EXPECT_LE(0.8 * (1.0 + f), 1.0 + 1e-12);
  }
}

// The scale multiplies every spread: the same seed at scale 2 deviates exactly twice as far
// (the same uniform draws; 1e-12 relative for the roundings of adding to the nominal numbers).
TEST(SimRobotVariation, ScaleMultipliesEverySpread) {
  Deviations one, two;
  Collect(Draw(3, 1.0), &one);
  Collect(Draw(3, 2.0), &two);
  auto expect_twice = [](const std::string& what, const std::vector<double>& a,
                         const std::vector<double>& b) {
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i)
      EXPECT_NEAR(b[i], 2.0 * a[i], 1e-12 * std::abs(a[i]) + 1e-17) << what;
  };
  expect_twice("link offset", one.link_offset_m, two.link_offset_m);
  expect_twice("foot radius", one.foot_radius_m, two.foot_radius_m);
  expect_twice("mass", one.mass_fraction, two.mass_fraction);
  expect_twice("payload", one.payload_m, two.payload_m);
  expect_twice("encoder zero", one.zero_offset_rad, two.zero_offset_rad);
  expect_twice("friction", one.friction_fraction, two.friction_fraction);
  expect_twice("start position", one.initial_position_m, two.initial_position_m);
  expect_twice("start yaw", one.initial_yaw_rad, two.initial_yaw_rad);
  // Backlash blends from the encoder model's widths (scale 0) to the drawn ones (scale 1).
  const RobotVariation half = Draw(3, 0.5);
  const Eigen::VectorXd encoder = Eigen::VectorXd::Constant(12, 0.035);
  const Eigen::VectorXd b = half.VariedBacklash(encoder, 0.035);
  EXPECT_LT((b - 0.5 * (encoder + half.backlash_draw_rad)).norm(), 1e-15);
  // The range follows encoders.backlash, and backlash 0 stays 0.
  EXPECT_LT((Draw(3).VariedBacklash(encoder, 0.07) - 2.0 * Draw(3).backlash_draw_rad).norm(), 1e-15);
  EXPECT_TRUE(Draw(3).VariedBacklash(Eigen::VectorXd::Zero(12), 0.0).isZero(0.0));
}

TEST(SimRobotVariation, SameSeedSameRobotOtherSeedOtherRobot) {
  const RobotVariation a = Draw(5);
  const RobotVariation b = Draw(5);
  const RobotVariation c = Draw(6);
  EXPECT_EQ(BuildMjcf(a.robot, a.physics), BuildMjcf(b.robot, b.physics));
  EXPECT_EQ(WriteUrdf(a.robot), WriteUrdf(b.robot));
  EXPECT_EQ(a.encoder_zero_offset_rad, b.encoder_zero_offset_rad);
  EXPECT_EQ(a.initial_yaw_rad, b.initial_yaw_rad);
  EXPECT_NE(BuildMjcf(a.robot, a.physics), BuildMjcf(c.robot, c.physics));
  EXPECT_NE(a.encoder_zero_offset_rad, c.encoder_zero_offset_rad);
  EXPECT_NE(a.physics.friction, c.physics.friction);
  // The varied robot is a different MuJoCo model from the nominal one, feet with their own friction.
  const std::string mjcf = BuildMjcf(a.robot, a.physics);
  EXPECT_NE(mjcf, BuildMjcf(Nominal(), MjcfOptions()));
  EXPECT_NE(mjcf.find("priority=\"1\""), std::string::npos);
}

// The option keys: listed (freedog-sim --list), settable, recorded in dataset.yaml's notes.
TEST(SimRobotVariation, OptionKeys) {
  SimScenarioOptions options = ScenarioPreset("walk_straight");
  std::vector<std::string> keys;
  for (const ScenarioOptionKey& k : ScenarioOptionKeys(options)) keys.push_back(k.key);
  for (const char* key : {"physics.variation", "variation.link_offset", "variation.foot_radius",
                          "variation.mass", "variation.payload_offset", "variation.encoder_zero_offset",
                          "variation.backlash_min", "variation.backlash_max", "variation.friction",
                          "variation.foot_friction", "variation.initial_position", "variation.initial_yaw"}) {
    EXPECT_NE(std::find(keys.begin(), keys.end(), key), keys.end()) << key;
  }
  std::string error;
  ASSERT_TRUE(SetScenarioOption(&options, "physics.variation", "0.5", &error)) << error;
  EXPECT_EQ(options.variation.scale, 0.5);
  EXPECT_NE(DescribeScenarioOptions(options).find(" physics.variation=0.5 "), std::string::npos);
  ASSERT_TRUE(SetScenarioOption(&options, "physics.variation", "5", &error)) << error;
  EXPECT_FALSE(options.IsValid(&error));
}

// A short run on a varied robot: truth/robot.urdf is the robot drawn for the seed, and the
// truth calibration lists what was drawn.
TEST(SimRobotVariation, RunRecordsTheSimulatedRobot) {
  SimScenarioOptions options = ScenarioPreset("walk_straight");
  options.gait.steps = 2;
  const SimResult run = RunSimulation(Nominal(), options, 11);
  const RobotVariation drawn = DrawRobotVariation(Nominal(), options.physics, options.variation, 11);
  const Dataset& ds = run.dataset;
  ASSERT_FALSE(ds.truth.robot_urdf.empty());
  const RobotModel read = RobotModel::FromUrdfString(ds.truth.robot_urdf, "truth/robot.urdf");
  EXPECT_EQ(WriteUrdf(read), WriteUrdf(drawn.robot));
  ASSERT_TRUE(ds.truth.calibration.has_value());
  const auto& noise = ds.truth.calibration->noise;
  for (int j = 0; j < 12; ++j) {
    const std::string& joint = Nominal().joint_names()[j];
    EXPECT_EQ(noise.at("encoder_zero_offset_" + joint), drawn.encoder_zero_offset_rad[j]);
    EXPECT_GE(noise.at("backlash_" + joint), 0.02);
    EXPECT_LE(noise.at("backlash_" + joint), 0.06);
  }
  for (int f = 0; f < 4; ++f)
    EXPECT_EQ(noise.at("foot_friction_" + Nominal().foot_names()[f]), drawn.physics.foot_friction[f]);
  EXPECT_EQ(noise.at("ground_friction"), drawn.physics.friction);
  // The nominal calibration keeps stating the nominal figures and nothing that was drawn.
  EXPECT_EQ(ds.calibration.noise.at("encoder_backlash"), options.encoders.backlash_rad);
  EXPECT_EQ(ds.calibration.noise.count("encoder_zero_offset_fl_hx"), 0u);
  // The robot starts where it was put down: the nominal run's start (the planned one) moved
  // by the drawn jitter. The first truth sample is the state as set (1e-15: rounding).
  options.variation.scale = 0.0;
  const BodyStateSample nominal_start = RunSimulation(Nominal(), options, 11).dataset.truth.body.front();
  const BodyStateSample& start = ds.truth.body.front();
  EXPECT_LT((start.p_w_b - nominal_start.p_w_b - drawn.initial_offset_m).norm(), 1e-15);
  EXPECT_EQ(nominal_start.q_w_b.coeffs(), Eigen::Quaterniond::Identity().coeffs());
  EXPECT_NEAR(2.0 * std::atan2(start.q_w_b.z(), start.q_w_b.w()), drawn.initial_yaw_rad, 1e-15);
}

}  // namespace
}  // namespace freedog
