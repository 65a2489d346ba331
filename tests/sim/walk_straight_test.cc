#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "datasets/sim/simulation.h"
#include "kinematics/gravity.h"
#include "kinematics/robot_model.h"

namespace freedog {
namespace {

// The thesis §4.4 odometry trial: 40 crawl steps of 8 cm, ~55 s, the body travels ~0.8 m.
// One run shared by the tests below (about 1-2 s in Release).
const SimResult& WalkStraightSeed0() {
  static const SimResult result = RunSimulation(RobotModel::LittleDog(), ScenarioPreset("walk_straight"), 0);
  return result;
}

TEST(SimWalkStraight, CompletesFortyStepsWithoutFalling) {
  const SimSummary& s = WalkStraightSeed0().summary;
  std::cout << s.BriefReport() << "\n";
  EXPECT_EQ(s.steps_planned, 40);
  EXPECT_EQ(s.steps_completed, 40);
  EXPECT_FALSE(s.body_touched_ground);
  EXPECT_EQ(s.ik_failures, 0);
  EXPECT_NEAR(s.sim_time_s, 40 * 1.375 + 1.0, 1e-9);
  // Level body: roll and pitch stay small.
  EXPECT_LT(s.max_tilt_rad, 0.1);
}

TEST(SimWalkStraight, TravelsEightyCentimetresAtSteadyHeight) {
  const SimSummary& s = WalkStraightSeed0().summary;
  EXPECT_NEAR(s.distance_m, 0.8, 0.1);
  EXPECT_LT(s.max_height_deviation_m, 0.02);
}

// The heading controller holds the commanded line (W's x axis) on the mocap pose. Issue
// targets for walk_straight: final lateral offset <= 3 cm and yaw <= 2 degrees.
TEST(SimWalkStraight, HoldsItsHeadingAndLine) {
  const DatasetTruth& truth = WalkStraightSeed0().dataset.truth;
  const BodyStateSample& end = truth.body.back();
  const Eigen::Vector3d x_w = end.q_w_b * Eigen::Vector3d::UnitX();
  EXPECT_LT(std::abs(end.p_w_b.y()), 0.03);
  EXPECT_LT(std::abs(std::atan2(x_w.y(), x_w.x())), 2.0 * M_PI / 180.0);
  // Open loop, the same walk turns (-25 degrees measured, docs/littledog.md) and ends
  // decimetres off the line: the controller is what holds it.
  SimScenarioOptions open_loop = ScenarioPreset("walk_straight");
  open_loop.steering = "none";
  open_loop.gait.steps = 20;
  const SimSummary drifted = RunSimulation(RobotModel::LittleDog(), open_loop, 0).summary;
  EXPECT_GT(std::abs(drifted.lateral_drift_m), 0.03);
}

// truth/stances.csv separates sliding from rolling per stance (contact_truth.h).
TEST(SimWalkStraight, TruthSeparatesRollingFromSliding) {
  const SimResult& r = WalkStraightSeed0();
  const DatasetTruth& truth = r.dataset.truth;
  // 40 steps: each foot's 10 lift-offs plus its final stance, and a few more where a foot's
  // contact broke for longer than the bridged 20 ms.
  ASSERT_GE(truth.stances.size(), 44u);
  EXPECT_LT(truth.stances.size(), 44u * 2);
  int slips = 0;
  std::vector<double> slides;
  for (const StanceSample& s : truth.stances) {
    EXPECT_LE(s.t_start_ns, s.t_end_ns);
    EXPECT_GE(s.slide_m, 0.0);
    slides.push_back(s.slide_m);
    slips += s.slip;
  }
  EXPECT_EQ(slips, r.summary.slip_events);
  // On grippy ground (mu 0.6-1.0) a loaded foot holds: half the stances slide less than
  // 1 mm, half the 2 mm of a slip event (seeds 0-4: 0.5-1.3 mm). Counting the sliding of the
  // unloading foot as well put the median at 2.7 mm (contact_truth.h, min_load_n).
  std::nth_element(slides.begin(), slides.begin() + slides.size() / 2, slides.end());
  EXPECT_LT(slides[slides.size() / 2], 1e-3);
  // The feet roll: the lower legs pitch by about 0.3 rad per stance as the body passes over
  // them, r theta = 3 mm; summed rolled distance of each foot above a centimetre.
  const ContactSample& last = truth.contacts.back();
  ASSERT_EQ(last.roll_m.size(), 4);
  EXPECT_GT(last.roll_m.minCoeff(), 0.01);
  EXPECT_GT(r.summary.mean_stance_roll_m, 2e-3);
}

TEST(SimWalkStraight, TruthHasContactsAndSlip) {
  const SimResult& r = WalkStraightSeed0();
  const DatasetTruth& truth = r.dataset.truth;
  ASSERT_FALSE(truth.contacts.empty());
  EXPECT_EQ(truth.body.size(), truth.contacts.size());
  // 1 kHz truth over 56 s.
  EXPECT_EQ(truth.body.size(), 56001u);
  // Every foot was off the ground at some point (it stepped) and on it most of the time.
  for (int f = 0; f < 4; ++f) {
    int in_contact = 0;
    for (const ContactSample& c : truth.contacts) in_contact += c.contact[f];
    const double fraction = static_cast<double>(in_contact) / truth.contacts.size();
    EXPECT_GT(fraction, 0.75) << "foot " << f;
    EXPECT_LT(fraction, 0.99) << "foot " << f;
  }
  const Eigen::VectorXd& slip = truth.contacts.back().slip_m;
  EXPECT_GT(slip.minCoeff(), 0.0);
  // Sliding (a path length, summed over the four feet) stays at millimetres per foot per
  // step, and the net motion of a stance foot centre at a few millimetres (rolling included).
  EXPECT_LT(r.summary.mean_slip_per_step_m, 0.05);
  EXPECT_GT(r.summary.mean_stance_foot_motion_m, 1e-4);
  EXPECT_LT(r.summary.mean_stance_foot_motion_m, 0.006);
  EXPECT_LT(r.summary.max_stance_foot_motion_m, 0.02);
  // Cumulative: never decreasing.
  for (size_t i = 1; i < truth.contacts.size(); i += 97)
    EXPECT_LE((truth.contacts[i - 1].slip_m - truth.contacts[i].slip_m).maxCoeff(), 0.0);
}

TEST(SimWalkStraight, SensorStreamsHaveTheirRates) {
  const Dataset& d = WalkStraightSeed0().dataset;
  EXPECT_EQ(d.joints.size(), 5601u);  // 100 Hz
  EXPECT_EQ(d.imu.size(), 5601u);
  EXPECT_EQ(d.feet.size(), 5601u);
  EXPECT_NEAR(static_cast<double>(d.mocap.size()), 56.0 * 120.0, 2.0);
  EXPECT_EQ(d.joints[1].t_ns - d.joints[0].t_ns, 10000000);
  EXPECT_EQ(d.joint_names.size(), 12u);
  EXPECT_EQ(d.joints[0].q.size(), 12);
  // The IMU sees gravity (plus its bias) on average, and the body barely turns.
  Eigen::Vector3d accel = Eigen::Vector3d::Zero(), gyro = Eigen::Vector3d::Zero();
  for (const ImuSample& s : d.imu) {
    accel += s.accel / d.imu.size();
    gyro += s.gyro / d.imu.size();
  }
  EXPECT_NEAR(accel.z(), kGravity, 0.2);
  EXPECT_LT(accel.head<2>().norm(), 0.2);
  EXPECT_LT(gyro.norm(), 0.03);
  // The foot sensors carry the robot's weight between them (gains within ~10 %).
  const double weight = RobotModel::LittleDog().total_mass() * kGravity;
  double load = 0.0;
  for (const FootForceSample& f : d.feet) load += f.force.sum() / d.feet.size();
  EXPECT_NEAR(load, weight, 0.25 * weight);
  // Mocap follows the truth within its sub-millimetre noise.
  const DatasetTruth& truth = d.truth;
  for (size_t i = 0; i < d.mocap.size(); i += 500) {
    const MocapSample& m = d.mocap[i];
    const size_t k = static_cast<size_t>(m.t_ns / 1000000);
    EXPECT_LT((m.p - truth.body[k].p_w_b).norm(), 0.005);
  }
}

// The accelerometer agrees with the simulated motion: each 100 Hz sample, less the true
// initial bias and rotated by the true orientation, integrates to the truth's velocity
// change over its interval (t - 10 ms, t] within the white noise the calibration states
// (0.002 m/s^2/sqrt(Hz), 0.02 m/s^2 per sample). The tolerance, 0.0185-0.0225, covers the
// sampling spread of ~5000 samples (1 %) and the bias random walk (< 1e-3 m/s^2 in 56 s).
// MuJoCo's own accelerometer, read at the start of each step, gave 0.024-0.044: it misses
// the Euler integrator's implicit joint damping (imu_increments.h).
TEST(SimWalkStraight, AccelerometerIntegratesToTheTruthMotion) {
  const Dataset& d = WalkStraightSeed0().dataset;
  ASSERT_TRUE(d.truth.calibration.has_value());
  const auto& noise = d.truth.calibration->noise;
  const Eigen::Vector3d bias(noise.at("accel_bias_initial_x"), noise.at("accel_bias_initial_y"),
                             noise.at("accel_bias_initial_z"));
  const std::vector<BodyStateSample>& body = d.truth.body;  // 1 kHz, body[k] at k ms
  const Eigen::Vector3d g(0.0, 0.0, -kGravity);
  Eigen::Vector3d sum_sq = Eigen::Vector3d::Zero();
  int n = 0;
  for (size_t i = 1; i < d.imu.size(); ++i) {
    const size_t a = static_cast<size_t>(d.imu[i - 1].t_ns / 1000000);
    const size_t b = static_cast<size_t>(d.imu[i].t_ns / 1000000);
    ASSERT_LT(b, body.size());
    Eigen::Vector3d dv_predicted = Eigen::Vector3d::Zero();
    for (size_t k = a; k < b; ++k) dv_predicted += (body[k].q_w_b * (d.imu[i].accel - bias) + g) * 1e-3;
    const Eigen::Vector3d dv_true = body[b].v_w_b - body[a].v_w_b;
    const double dt = 1e-9 * static_cast<double>(d.imu[i].t_ns - d.imu[i - 1].t_ns);
    sum_sq += (body[a].q_w_b.conjugate() * (dv_predicted - dv_true) / dt).cwiseAbs2();
    ++n;
  }
  ASSERT_GT(n, 5000);
  for (int axis = 0; axis < 3; ++axis) {
    const double rms = std::sqrt(sum_sq[axis] / n);
    EXPECT_GT(rms, 0.0185) << "axis " << axis;
    EXPECT_LT(rms, 0.0225) << "axis " << axis;
  }
}

}  // namespace
}  // namespace freedog

namespace freedog {
namespace {

// The friction option reaches the physics: on a very slippery floor (0.1) the same 8 steps
// slide clearly more, and the crawl still does not fall.
TEST(SimWalkStraight, LowFrictionSlipsMore) {
  const RobotModel robot = RobotModel::LittleDog();
  SimScenarioOptions options = ScenarioPreset("walk_straight");
  options.gait.steps = 8;
  const SimSummary grippy = RunSimulation(robot, options, 0).summary;
  options.physics.friction = 0.1;
  const SimSummary slippery = RunSimulation(robot, options, 0).summary;
  std::cout << "friction 0.8: " << grippy.BriefReport() << "\nfriction 0.1: " << slippery.BriefReport()
            << "\n";
  EXPECT_EQ(slippery.steps_completed, 8);
  EXPECT_FALSE(slippery.body_touched_ground);
  EXPECT_GT(slippery.slip_m.sum(), 2.0 * grippy.slip_m.sum());
}

}  // namespace
}  // namespace freedog
