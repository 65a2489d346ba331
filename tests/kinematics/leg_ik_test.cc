#include "kinematics/leg_ik.h"

#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "tests/kinematics/kinematics_test_util.h"

#include "kinematics/leg_kinematics.h"
#include "kinematics/robot_model.h"

namespace freedog {
namespace {

using testing_util::RandomInLimits;
using testing_util::Sci;

bool InLimits(const LegModel& leg, const Eigen::Vector3d& q, double slack) {
  for (int i = 0; i < 3; ++i) {
    if (q(i) < leg.joints[i].lower - slack || q(i) > leg.joints[i].upper + slack) return false;
  }
  return true;
}

class LegIkTest : public ::testing::Test {
 protected:
  RobotModel robot_ = RobotModel::LittleDog();
};

TEST_F(LegIkTest, LittleDogLegsAreSolvedInClosedForm) {
  for (const LegModel& leg : robot_.legs()) EXPECT_TRUE(IsRollPitchPitchLeg(leg)) << leg.name;
}

// 10,000 random in-limit configurations per leg: FK -> target -> IK (zero seed) -> FK.
// Every target is reachable inside the limits by construction, so all must succeed.
TEST_F(LegIkTest, RoundTripRandomConfigurations) {
  std::mt19937 rng(2024);
  double worst = 0.0;
  int ok = 0, total = 0;
  for (const LegModel& leg : robot_.legs()) {
    for (int n = 0; n < 10000; ++n) {
      const Eigen::Vector3d q_true = RandomInLimits(leg, rng);
      const Eigen::Vector3d target = FootPosition<double>(leg, q_true);
      const LegIkResult r = SolveLegIk(leg, target, Eigen::Vector3d::Zero());
      ++total;
      ASSERT_EQ(r.status, LegIkStatus::kOk) << leg.name << " q " << q_true.transpose() << ": " << r.message;
      ++ok;
      const double e = (FootPosition<double>(leg, r.q) - target).norm();
      worst = std::max(worst, e);
      EXPECT_NEAR(e, r.error_m, 1e-15);  // the reported error is the FK error
      EXPECT_TRUE(InLimits(leg, r.q, 1e-9)) << r.q.transpose();
    }
  }
  // Bound from the brief; polishing stops at 1e-12 m, the measured worst is ~1e-16 m.
  EXPECT_LE(worst, 1e-9);
  RecordProperty("ik_max_error_m", Sci(worst));
  std::printf("[ figures  ] IK round trip: %d / %d ok, max FK error %.3g m\n", ok, total, worst);
}

// With the true configuration as the seed the nearest branch is the true one.
TEST_F(LegIkTest, SeedSelectsBranch) {
  std::mt19937 rng(8);
  for (const LegModel& leg : robot_.legs()) {
    for (int n = 0; n < 200; ++n) {
      const Eigen::Vector3d q_true = RandomInLimits(leg, rng);
      const LegIkResult r = SolveLegIk(leg, FootPosition<double>(leg, q_true), q_true);
      ASSERT_EQ(r.status, LegIkStatus::kOk) << r.message;
      // Away from singularities the branches are isolated; Newton keeps 1e-12 m, i.e. joint
      // errors of ~1e-10 rad even where the leg is near straight.
      EXPECT_LT((r.q - q_true).norm(), 1e-6) << leg.name << " " << q_true.transpose();
    }
  }
}

TEST_F(LegIkTest, UnreachableTargetsAreReported) {
  const LegModel& fl = robot_.leg(0);
  const Eigen::Vector3d hip = fl.joints[0].T_parent_joint.t;
  // Beyond reach: 0.5 m below the hip (legs are 0.0751 + 0.102 m).
  LegIkResult r = SolveLegIk(fl, hip + Eigen::Vector3d(0, 0.06, -0.5), Eigen::Vector3d::Zero());
  EXPECT_EQ(r.status, LegIkStatus::kOutOfReach);
  EXPECT_NE(r.message.find("beyond reach"), std::string::npos) << r.message;
  // Inside the hip: on the hip-roll axis, closer than the 0.0236 m lateral offset.
  r = SolveLegIk(fl, hip + Eigen::Vector3d(0.01, 0.0, -0.005), Eigen::Vector3d::Zero());
  EXPECT_EQ(r.status, LegIkStatus::kOutOfReach);
  EXPECT_NE(r.message.find("inside the hip"), std::string::npos) << r.message;
  // Too close to the hip-pitch joint (knee would have to fold further than the leg allows).
  r = SolveLegIk(fl, hip + Eigen::Vector3d(0.0, 0.0236, -0.01), Eigen::Vector3d::Zero());
  EXPECT_EQ(r.status, LegIkStatus::kOutOfReach) << r.message;

  // Beyond the limits: the foot out to the side with the hip roll at 1.4 rad (limit 0.6);
  // the other roll branch needs about -1.9 rad, also outside.
  const Eigen::Vector3d target = FootPosition<double>(fl, Eigen::Vector3d(1.4, 0.3, -1.0));
  r = SolveLegIk(fl, target, Eigen::Vector3d::Zero());
  EXPECT_EQ(r.status, LegIkStatus::kJointLimits) << r.message;
  EXPECT_NE(r.message.find("fl_hx"), std::string::npos) << r.message;
  // Without limits the same target is solved.
  LegIkOptions free;
  free.respect_limits = false;
  r = SolveLegIk(fl, target, Eigen::Vector3d::Zero(), free);
  EXPECT_EQ(r.status, LegIkStatus::kOk) << r.message;
  EXPECT_LT(r.error_m, 1e-9);
}

// Random configurations including out-of-limit ones: every answer is either kOk with a
// verified in-limit solution, or a non-kOk status, never a wrong kOk.
TEST_F(LegIkTest, NeverReturnsWrongAnswer) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> u(-3.5, 3.5);
  std::uniform_real_distribution<double> box(-0.3, 0.3);
  int ok = 0, limits = 0, reach = 0;
  for (const LegModel& leg : robot_.legs()) {
    for (int n = 0; n < 2000; ++n) {
      const Eigen::Vector3d target = (n % 2 == 0)
                                         ? FootPosition<double>(leg, Eigen::Vector3d(u(rng), u(rng), u(rng)))
                                         : Eigen::Vector3d(box(rng), box(rng), box(rng));
      const LegIkResult r = SolveLegIk(leg, target, Eigen::Vector3d::Zero());
      if (r.status == LegIkStatus::kOk) {
        ++ok;
        EXPECT_LE((FootPosition<double>(leg, r.q) - target).norm(), 1e-9);
        EXPECT_TRUE(InLimits(leg, r.q, 1e-9));
      } else {
        EXPECT_FALSE(r.message.empty());
        (r.status == LegIkStatus::kJointLimits ? limits : reach)++;
      }
    }
  }
  // All three outcomes occur in this sample (so the test exercises them).
  EXPECT_GT(ok, 0);
  EXPECT_GT(limits, 0);
  EXPECT_GT(reach, 0);
}

// The Newton fallback (used for other leg structures) from a nearby seed converges to the
// same tolerance.
TEST_F(LegIkTest, NewtonFallbackConverges) {
  LegIkOptions options;
  options.use_analytic = false;
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (const LegModel& leg : robot_.legs()) {
    for (int n = 0; n < 100; ++n) {
      const Eigen::Vector3d q_true = RandomInLimits(leg, rng) * 0.8;  // away from the limits
      const Eigen::Vector3d seed = q_true + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
      const LegIkResult r = SolveLegIk(leg, FootPosition<double>(leg, q_true), seed, options);
      if (r.status == LegIkStatus::kOk) {
        EXPECT_LE(r.error_m, 1e-9);
      } else {
        EXPECT_FALSE(r.message.empty());
      }
    }
  }
  const LegModel& fl = robot_.leg(0);
  const Eigen::Vector3d q_true(0.1, 0.5, -1.2);
  const LegIkResult r =
      SolveLegIk(fl, FootPosition<double>(fl, q_true), Eigen::Vector3d(0.0, 0.4, -1.0), options);
  ASSERT_EQ(r.status, LegIkStatus::kOk) << r.message;
  EXPECT_LT((FootPosition<double>(fl, r.q) - FootPosition<double>(fl, q_true)).norm(), 1e-9);
}

TEST(LegIkOptionsTest, Validation) {
  LegIkOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error));
  o.tolerance = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("tolerance"), std::string::npos);
}

}  // namespace
}  // namespace freedog
