#include "estimation/odometry/contact_detection.h"
#include "kinematics/leg_ik.h"

#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "tests/estimation/odometry/trials_for_tests.h"
#include "tests/kinematics/kinematics_test_util.h"

namespace freedog {
namespace testing_util {
namespace {

struct Counts {
  int tp = 0, fp = 0, fn = 0, tn = 0;
  double precision() const { return tp / static_cast<double>(tp + fp); }
  double recall() const { return tp / static_cast<double>(tp + fn); }
};

struct Cues {
  bool force = true;
  bool kinematics = true;
  bool schedule = false;
  // Rough ground: each stance puts its foot this far above or below the others (uniform in
  // +-bumps_m, drawn at touchdown) and the height cue reads that offset [m].
  double bumps_m = 0.0;
};

// Synthetic sensor signals from the rolling crawl's truth:
//  * force: the body weight (27 N) shared by the stance feet, plus a drifting offset
//    (1 N at the start, +3 N over the 55 s, i.e. above the 3 N force threshold by the end, so
//    it must be compensated) and N(0, 0.8 N) noise;
//  * kinematics: the true foot-centre height above the stance plane (z - r) with N(0, 1 mm)
//    and the true foot speed plus |N(0, 5 mm/s)|;
//  * schedule: the true stance flags (the plan), when enabled.
std::array<Counts, 4> RunDetector(const ContactDetectorOptions& options, const Cues& cues, unsigned seed) {
  const SyntheticTrial& trial = RollingFootCrawl();
  const double r = TestRobot().leg(0).foot_radius;
  std::mt19937 rng(seed);
  std::normal_distribution<double> force_noise(0.0, 0.8), height_noise(0.0, 1e-3), speed_noise(0.0, 5e-3);
  std::uniform_real_distribution<double> bump(-cues.bumps_m, cues.bumps_m);
  std::array<double, 4> ground{};
  ContactDetector detector(options);
  detector.SetContact(trial.ticks[0].stance);
  std::array<Counts, 4> counts;
  for (size_t k = 1; k < trial.ticks.size(); ++k) {
    const SyntheticTick& tick = trial.ticks[k];
    const SyntheticTick& prev = trial.ticks[k - 1];
    const double t = 1e-9 * tick.t_ns;
    int stance = 0;
    for (bool s : tick.stance) stance += s;
    ContactEvidence evidence;
    for (int i = 0; i < 4; ++i) {
      const double drift = 1.0 + 3.0 * t / 55.0;
      if (cues.force) evidence[i].force_n = (tick.stance[i] ? 27.0 / stance : 0.0) + drift + force_noise(rng);
      if (tick.stance[i] && !prev.stance[i]) ground[i] = bump(rng);
      if (cues.kinematics) {
        evidence[i].height_m = tick.p_w_f[i].z() - r + (tick.stance[i] ? ground[i] : 0.0) + height_noise(rng);
        evidence[i].speed_mps = (tick.p_w_f[i] - prev.p_w_f[i]).norm() / 0.01 + std::abs(speed_noise(rng));
      }
      if (cues.schedule) evidence[i].schedule = tick.stance[i] ? 1 : 0;
    }
    const ContactEstimate& estimate = detector.Update(evidence);
    for (int i = 0; i < 4; ++i) {
      const bool truth = tick.stance[i];
      const bool said =
          cues.force && !cues.kinematics && !cues.schedule ? estimate.force_contact[i] : estimate.contact[i];
      Counts& c = counts[i];
      if (truth && said) ++c.tp;
      if (!truth && said) ++c.fp;
      if (truth && !said) ++c.fn;
      if (!truth && !said) ++c.tn;
    }
  }
  return counts;
}

void ExpectAtLeast(const std::array<Counts, 4>& counts, double bound, const char* name) {
  for (int i = 0; i < 4; ++i) {
    std::printf("%s leg %d: precision %.4f recall %.4f\n", name, i, counts[i].precision(),
                counts[i].recall());
    ::testing::Test::RecordProperty(std::string(name) + "_leg" + std::to_string(i) + "_precision",
                                    Sci(counts[i].precision()));
    ::testing::Test::RecordProperty(std::string(name) + "_leg" + std::to_string(i) + "_recall",
                                    Sci(counts[i].recall()));
    EXPECT_GE(counts[i].precision(), bound) << name << " leg " << i;
    EXPECT_GE(counts[i].recall(), bound) << name << " leg " << i;
  }
}

// Each leg has ~10 swings of ~89 ticks and ~4600 stance ticks; a detector that is late by a
// few ticks at each touchdown and lift-off still scores > 98 %. Required: 95 %.
TEST(ContactDetector, FusedForceAndKinematicsAbove95Percent) {
  ExpectAtLeast(RunDetector({}, Cues{true, true, false}, 11), 0.95, "fused");
}

TEST(ContactDetector, ForceAloneWithDriftCompensationAbove95Percent) {
  ExpectAtLeast(RunDetector({}, Cues{true, false, false}, 12), 0.95, "force");
}

TEST(ContactDetector, KinematicsAloneAbove95Percent) {
  ExpectAtLeast(RunDetector({}, Cues{false, true, false}, 13), 0.95, "kinematics");
}

// On +-1.5 cm bumps (walk_rough's amplitude) a stance foot reads up to 1.5 cm above the
// others, which the 2 mm height scale calls airborne against the force. The learned
// roughness (height_roughness_rate) widens the scale; without it the fused recall falls.
TEST(ContactDetector, RoughGroundWidensTheHeightCue) {
  ContactDetectorOptions fixed;
  fixed.height_roughness_rate = 0.0;
  const std::array<Counts, 4> learned = RunDetector({}, Cues{true, true, false, 0.015}, 15);
  const std::array<Counts, 4> without = RunDetector(fixed, Cues{true, true, false, 0.015}, 15);
  for (int i = 0; i < 4; ++i) {
    std::printf("rough leg %d: recall %.4f learned, %.4f fixed scale; precision %.4f / %.4f\n", i,
                learned[i].recall(), without[i].recall(), learned[i].precision(), without[i].precision());
    EXPECT_LT(without[i].recall(), learned[i].recall()) << i;
  }
  ExpectAtLeast(learned, 0.95, "rough");
}

TEST(ContactDetector, AllCuesWithScheduleAbove95Percent) {
  ExpectAtLeast(RunDetector({}, Cues{true, true, true}, 14), 0.95, "all_cues");
}

// Without the baseline (rate ~0) the drift passes the 3 N threshold after ~37 s and flight
// samples read as contact: the precision must drop below the compensated detector's.
TEST(ContactDetector, DriftCompensationMatters) {
  ContactDetectorOptions frozen;
  frozen.baseline_rate = 1e-12;
  const std::array<Counts, 4> without = RunDetector(frozen, Cues{true, false, false}, 12);
  const std::array<Counts, 4> with = RunDetector({}, Cues{true, false, false}, 12);
  for (int i = 0; i < 4; ++i) {
    EXPECT_LT(without[i].precision(), with[i].precision()) << i;
    EXPECT_LT(without[i].precision(), 0.97) << i;
  }
}

// At the true pose the kinematic cues are the truth: stance feet sit on the plane z = r
// through the stance centres (height 0 within the generator's 1e-9 m IK acceptance) and
// roll at < 1 cm/s; swing feet are up to 3 cm high.
TEST(ContactDetector, KinematicEvidenceFromTruePoses) {
  const SyntheticTrial& trial = RollingFootCrawl();
  const GroundPlane centres{Eigen::Vector3d::UnitZ(), TestRobot().leg(0).foot_radius};
  double max_stance_height = 0.0, max_stance_speed = 0.0, max_swing_height = 0.0;
  for (size_t k = 1; k < 1500; ++k) {
    const SyntheticTick& a = trial.ticks[k - 1];
    const SyntheticTick& b = trial.ticks[k];
    const ContactEvidence e =
        KinematicContactEvidence(TestRobot(), a.T_w_b, a.q, b.T_w_b, b.q, 0.01, centres);
    for (int i = 0; i < 4; ++i) {
      if (b.stance[i] && a.stance[i]) {
        max_stance_height = std::max(max_stance_height, std::abs(e[i].height_m));
        max_stance_speed = std::max(max_stance_speed, e[i].speed_mps);
      } else if (!b.stance[i]) {
        max_swing_height = std::max(max_swing_height, e[i].height_m);
      }
    }
  }
  EXPECT_LT(max_stance_height, 1e-8);
  EXPECT_LT(max_stance_speed, 0.01);
  EXPECT_NEAR(max_swing_height, 0.03, 1e-3);
  EXPECT_FALSE(std::isfinite(KinematicContactEvidence(TestRobot(), Rigid3d(), Eigen::VectorXd::Zero(3),
                                                      Rigid3d(), Eigen::VectorXd::Zero(3), 0.01, centres)[0]
                                 .height_m));
}

TEST(ContactDetector, MissingCuesLeaveThePrior) {
  ContactDetector detector;
  const ContactEstimate& e = detector.Update(ContactEvidence{});
  for (int i = 0; i < 4; ++i) {
    EXPECT_DOUBLE_EQ(e.probability[i], 0.5);
    EXPECT_FALSE(e.contact[i]);
  }
  ContactDetectorOptions bad;
  bad.probability_on = 0.2;  // below probability_off
  EXPECT_THROW(ContactDetector{bad}, std::invalid_argument);
}

TEST(ContactDetector, RelativeEvidenceNeedsNoPositionEstimate) {
  // Nominal stance with the front-left foot lifted 2 cm and moved 1 cm forward between the
  // two ticks, the body pitched by 0.1 rad: heights and speeds relative to the other feet
  // come out exactly (up to IK round-off), whatever the body's position.
  const RobotModel robot = RobotModel::LittleDog();
  const Eigen::VectorXd q0 = robot.NominalStanceJoints();
  Eigen::VectorXd q1 = q0;
  const std::vector<Eigen::Vector3d> feet = robot.NominalStanceFeet();
  const Eigen::Quaterniond q_w_b(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()));
  // Foot target in B so that, seen level (in W axes), it is 2 cm higher and 1 cm ahead.
  const Eigen::Vector3d lifted_w = q_w_b * feet[0] + Eigen::Vector3d(0.01, 0.0, 0.02);
  const LegIkResult ik = SolveLegIk(robot.leg(0), q_w_b.conjugate() * lifted_w, q0.head<3>());
  ASSERT_EQ(ik.status, LegIkStatus::kOk);
  q1.head<3>() = ik.q;
  FootFlags reference;
  reference.fill(true);
  const ContactEvidence e = RelativeContactEvidence(robot, q_w_b, q0, q_w_b, q1, 0.01, reference);
  // The other three feet sit at the same height as each other only with the body level;
  // pitched, the front feet are lower than the hind ones: compare against that geometry.
  double z_others = 0.0;
  for (int j = 1; j < 4; ++j) z_others += (q_w_b * feet[j]).z() / 3.0;
  EXPECT_NEAR(e[0].height_m, lifted_w.z() - z_others, 1e-9);
  EXPECT_NEAR(e[0].speed_mps, std::hypot(0.01, 0.02) / 0.01, 1e-6);  // 2.24 m/s over 10 ms
  // The lifted foot is one of the three references of each other foot, so they see a third
  // of its motion: why a swing foot must leave the reference set once it is detected.
  for (int j = 1; j < 4; ++j) EXPECT_NEAR(e[j].speed_mps, std::hypot(0.01, 0.02) / 0.01 / 3.0, 1e-6);
  // No reference feet: no kinematic cue at all.
  FootFlags none{};
  EXPECT_TRUE(std::isnan(RelativeContactEvidence(robot, q_w_b, q0, q_w_b, q1, 0.01, none)[0].height_m));
}

}  // namespace
}  // namespace testing_util
}  // namespace freedog
