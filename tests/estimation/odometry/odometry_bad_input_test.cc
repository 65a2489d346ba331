// Every model survives bad input: it reports a status and a message and holds its state.
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "estimation/odometry/kinodynamic_odometry.h"
#include "estimation/odometry/naive_odometry.h"
#include "estimation/odometry/rolling_contact_odometry.h"
#include "tests/estimation/odometry/odometry_test_util.h"
#include "tests/estimation/odometry/trials_for_tests.h"

namespace freedog {
namespace testing_util {
namespace {

// given_normal: the ground normal is given instead of fitted at Initialize (which needs
// three stance feet).
std::vector<std::unique_ptr<LegOdometry>> AllModels(bool given_normal = false) {
  RollingContactOdometryOptions rolling;
  KinodynamicOdometryOptions kinodynamic;
  if (given_normal) {
    rolling.ground_normal = RollingContactOdometryOptions::GroundNormal::kGiven;
    kinodynamic.ground_normal = KinodynamicOdometryOptions::GroundNormal::kGiven;
  }
  std::vector<std::unique_ptr<LegOdometry>> models;
  models.push_back(std::make_unique<NaiveOdometry>(TestRobot()));
  models.push_back(std::make_unique<RollingContactOdometry>(TestRobot(), rolling));
  models.push_back(std::make_unique<KinodynamicOdometry>(TestRobot(), kinodynamic));
  return models;
}

bool SamePose(const Rigid3d& a, const Rigid3d& b) { return a.t == b.t && a.q.coeffs() == b.q.coeffs(); }

TEST(OdometryBadInput, UpdateBeforeInitialize) {
  for (auto& model : AllModels()) {
    EXPECT_EQ(model->Update(InputFor(RollingFootCrawl().ticks[1], true)), LegOdometryStatus::kNotInitialized)
        << model->name();
  }
}

TEST(OdometryBadInput, BadJointsTimestampsAndOrientationAreReportedAndHeld) {
  const SyntheticTrial& trial = RollingFootCrawl();
  for (auto& model : AllModels()) {
    SCOPED_TRACE(model->name());
    const SyntheticTick& t0 = trial.ticks[0];
    EXPECT_EQ(model->Initialize(t0.t_ns, t0.T_w_b, Eigen::VectorXd::Zero(5), t0.stance),
              LegOdometryStatus::kBadJoints);
    ASSERT_EQ(model->Initialize(t0.t_ns, t0.T_w_b, t0.q, t0.stance), LegOdometryStatus::kOk);
    for (int k = 1; k <= 10; ++k)
      ASSERT_EQ(model->Update(InputFor(trial.ticks[k], true)), LegOdometryStatus::kOk);
    const LegOdometryState before = model->state();

    LegOdometryInput nan_input = InputFor(trial.ticks[11], true);
    nan_input.q(4) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(model->Update(nan_input), LegOdometryStatus::kBadJoints);
    EXPECT_FALSE(model->state().message.empty());
    EXPECT_TRUE(SamePose(model->state().T_w_b, before.T_w_b));
    EXPECT_EQ(model->state().t_ns, before.t_ns);

    LegOdometryInput short_input = InputFor(trial.ticks[11], true);
    short_input.q = Eigen::VectorXd::Zero(11);
    EXPECT_EQ(model->Update(short_input), LegOdometryStatus::kBadJoints);

    EXPECT_EQ(model->Update(InputFor(trial.ticks[10], true)), LegOdometryStatus::kBadTimestamp);  // repeated
    EXPECT_EQ(model->Update(InputFor(trial.ticks[5], true)), LegOdometryStatus::kBadTimestamp);   // backwards
    EXPECT_TRUE(SamePose(model->state().T_w_b, before.T_w_b));

    if (std::string(model->name()) == "rolling_contact") {
      EXPECT_EQ(model->Update(InputFor(trial.ticks[11], false)), LegOdometryStatus::kBadOrientation);
      LegOdometryInput nan_q = InputFor(trial.ticks[11], true);
      nan_q.q_w_b.coeffs()(0) = std::numeric_limits<double>::quiet_NaN();
      EXPECT_EQ(model->Update(nan_q), LegOdometryStatus::kBadOrientation);
      EXPECT_TRUE(SamePose(model->state().T_w_b, before.T_w_b));
    }
    EXPECT_EQ(model->state().ticks, before.ticks);
  }
}

// A tick without stance feet: every model reports kTooFewStanceFeet and keeps a finite pose.
TEST(OdometryBadInput, TickWithNoStanceFeet) {
  const SyntheticTrial& trial = RollingFootCrawl();
  for (auto& model : AllModels(true)) {
    SCOPED_TRACE(model->name());
    const SyntheticTick& t0 = trial.ticks[0];
    ASSERT_EQ(model->Initialize(t0.t_ns, t0.T_w_b, t0.q, {false, false, false, false}),
              LegOdometryStatus::kOk);
    EXPECT_EQ(model->Update(InputFor(trial.ticks[1], true)), LegOdometryStatus::kTooFewStanceFeet);
    EXPECT_TRUE(model->state().T_w_b.t.allFinite());
    EXPECT_LT((model->state().T_w_b.t - t0.T_w_b.t).norm(), 1e-15);
    LegOdometryInput none = InputFor(trial.ticks[2], true);
    none.stance = {false, false, false, false};
    EXPECT_EQ(model->Update(none), LegOdometryStatus::kTooFewStanceFeet);
    EXPECT_EQ(model->state().held_ticks, 2);
  }
}

// Bad ticks sprinkled over the crawl (a NaN joint vector every 500 ticks, a repeated stamp
// every 700) are skipped and the models keep their noise-free accuracy: a skipped tick only
// lengthens the next interval to 20 ms, which the rolling and chain models integrate over.
// Bound 1 mm as for the clean trials.
TEST(OdometryBadInput, RecoversAfterSkippedTicks) {
  const SyntheticTrial& trial = RollingFootCrawl();
  for (auto& model : AllModels()) {
    SCOPED_TRACE(model->name());
    const bool naive = std::string(model->name()) == "naive";
    const SyntheticTrial& used = naive ? PointFootCrawl() : trial;
    const SyntheticTick& t0 = used.ticks[0];
    ASSERT_EQ(model->Initialize(t0.t_ns, t0.T_w_b, t0.q, t0.stance), LegOdometryStatus::kOk);
    int rejected = 0, expected = 0;
    for (size_t k = 1; k < used.ticks.size(); ++k) {
      LegOdometryInput input = InputFor(used.ticks[k], true);
      if (k % 500 == 0) {
        input.q.setConstant(std::numeric_limits<double>::quiet_NaN());
        rejected += model->Update(input) == LegOdometryStatus::kBadJoints;
        ++expected;
        continue;
      }
      ASSERT_EQ(model->Update(input), LegOdometryStatus::kOk) << k;
      if (k % 700 == 0) {
        rejected += model->Update(input) == LegOdometryStatus::kBadTimestamp;
        ++expected;
      }
    }
    EXPECT_EQ(rejected, expected);
    EXPECT_LT((model->state().T_w_b.t - used.ticks.back().T_w_b.t).norm(), 1e-3);
  }
}

}  // namespace
}  // namespace testing_util
}  // namespace freedog
