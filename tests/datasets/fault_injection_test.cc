#include "datasets/fault_injection.h"
#include "kinematics/gravity.h"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

namespace freedog {
namespace {

constexpr int64_t kMs = 1'000'000;

// 20 imu samples every 10 ms from t = 1 s (gyro.x = index), 10 joint samples every 20 ms
// from t = 1 s (q = [index, 10 + index]), one truth sample.
Dataset SmallDataset() {
  Dataset d;
  d.joint_names = {"a", "b"};
  for (int i = 0; i < 20; ++i) {
    ImuSample s;
    s.t_ns = 1000 * kMs + i * 10 * kMs;
    s.gyro = Eigen::Vector3d(i, 0.0, 0.0);
    s.accel = Eigen::Vector3d(0.0, 0.0, kGravity);
    d.imu.push_back(s);
  }
  for (int i = 0; i < 10; ++i) {
    JointSample s;
    s.t_ns = 1000 * kMs + i * 20 * kMs;
    s.q = Eigen::Vector2d(i, 10 + i);
    s.dq = Eigen::Vector2d(0.5, 0.5);
    d.joints.push_back(s);
  }
  BodyStateSample b;
  b.t_ns = 1000 * kMs;
  b.p_w_b = Eigen::Vector3d(1, 2, 3);
  d.truth.body.push_back(b);
  return d;
}

TEST(FaultInjectionTest, DefaultOptionsChangeNothing) {
  Dataset d = SmallDataset();
  const FaultInjectionReport r = InjectFaults(FaultInjectionOptions(), &d);
  EXPECT_EQ(r.imu_removed + r.duplicated + r.swapped + r.nan_samples, 0u);
  EXPECT_FALSE(r.encoder_jump);
  ASSERT_EQ(d.imu.size(), 20u);
  ASSERT_EQ(d.joints.size(), 10u);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(d.imu[i].gyro.x(), i);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(d.joints[i].q[0], i);
}

TEST(FaultInjectionTest, DropoutRemovesTheHalfOpenIntervalRelativeToTheFirstJointSample) {
  Dataset d = SmallDataset();
  FaultInjectionOptions o;
  o.imu_dropout_start_s = 0.05;     // t = 1.05 s: sample 5
  o.imu_dropout_duration_s = 0.03;  // up to 1.08 s exclusive: samples 5, 6, 7
  const FaultInjectionReport r = InjectFaults(o, &d);
  EXPECT_EQ(r.imu_removed, 3u);
  ASSERT_EQ(d.imu.size(), 17u);
  EXPECT_EQ(d.imu[4].gyro.x(), 4);
  EXPECT_EQ(d.imu[5].gyro.x(), 8);  // 5, 6, 7 gone; 8 (at the interval's end) kept
  EXPECT_EQ(d.joints.size(), 10u);  // joints untouched
  EXPECT_EQ(d.truth.body.size(), 1u);
}

TEST(FaultInjectionTest, DuplicatesRepeatEveryNthSampleRightAfterItself) {
  Dataset d = SmallDataset();
  FaultInjectionOptions o;
  o.duplicate_every_n = 4;
  const FaultInjectionReport r = InjectFaults(o, &d);
  EXPECT_EQ(r.duplicated, 5u + 2u);  // imu positions 4, 8, 12, 16, 20; joints 4, 8
  ASSERT_EQ(d.imu.size(), 25u);
  ASSERT_EQ(d.joints.size(), 12u);
  // imu: 0 1 2 3 3 4 5 6 7 7 8 ...
  EXPECT_EQ(d.imu[3].t_ns, d.imu[4].t_ns);
  EXPECT_EQ(d.imu[3].gyro, d.imu[4].gyro);
  EXPECT_EQ(d.imu[4].gyro.x(), 3);
  EXPECT_EQ(d.imu[5].gyro.x(), 4);
  EXPECT_EQ(d.imu[9].gyro.x(), 7);
  EXPECT_EQ(d.imu.back().gyro.x(), 19);
  EXPECT_EQ(d.imu[d.imu.size() - 2].gyro.x(), 19);
  // joints: 0 1 2 3 3 4 5 6 7 7 8 9
  EXPECT_EQ(d.joints[4].t_ns, d.joints[3].t_ns);
  EXPECT_EQ(d.joints[4].q, d.joints[3].q);
  EXPECT_EQ(d.joints[9].q[0], 7);
  EXPECT_EQ(d.joints[11].q[0], 9);
}

TEST(FaultInjectionTest, SwapsExchangeEveryNthSampleWithItsSuccessor) {
  Dataset d = SmallDataset();
  FaultInjectionOptions o;
  o.swap_every_n = 5;
  const FaultInjectionReport r = InjectFaults(o, &d);
  // imu pairs (positions 5,6), (10,11), (15,16): 0-based (4,5), (9,10), (14,15); the 20th has
  // no successor. joints: (4,5) only.
  EXPECT_EQ(r.swapped, 3u + 1u);
  ASSERT_EQ(d.imu.size(), 20u);
  const int expected_imu[20] = {0, 1, 2, 3, 5, 4, 6, 7, 8, 10, 9, 11, 12, 13, 15, 14, 16, 17, 18, 19};
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(d.imu[i].gyro.x(), expected_imu[i]) << i;
    EXPECT_EQ(d.imu[i].t_ns, 1000 * kMs + expected_imu[i] * 10 * kMs) << i;  // stamps travel with values
  }
  const int expected_joints[10] = {0, 1, 2, 3, 5, 4, 6, 7, 8, 9};
  for (int i = 0; i < 10; ++i) EXPECT_EQ(d.joints[i].q[0], expected_joints[i]) << i;
  // The stream now goes back in time exactly once per pair.
  int backwards = 0;
  for (size_t i = 1; i < d.imu.size(); ++i) backwards += d.imu[i].t_ns < d.imu[i - 1].t_ns;
  EXPECT_EQ(backwards, 3);
}

TEST(FaultInjectionTest, EncoderJumpPersistsFromItsTimeOnOneJointOnly) {
  Dataset d = SmallDataset();
  FaultInjectionOptions o;
  o.encoder_jump_time_s = 0.1;  // t = 1.1 s: joint sample 5 on
  o.encoder_jump_joint = 1;
  o.encoder_jump_rad = 0.25;
  const FaultInjectionReport r = InjectFaults(o, &d);
  EXPECT_TRUE(r.encoder_jump);
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(d.joints[i].q[0], i) << i;
    EXPECT_DOUBLE_EQ(d.joints[i].q[1], 10 + i + (i >= 5 ? 0.25 : 0.0)) << i;
    EXPECT_EQ(d.joints[i].dq, Eigen::Vector2d(0.5, 0.5)) << i;  // velocities untouched
  }
  EXPECT_EQ(d.imu.size(), 20u);

  Dataset late = SmallDataset();
  o.encoder_jump_time_s = 5.0;  // after the end
  EXPECT_FALSE(InjectFaults(o, &late).encoder_jump);
}

TEST(FaultInjectionTest, NanEveryNthImuSampleGetsANanGyroOnly) {
  Dataset d = SmallDataset();
  FaultInjectionOptions o;
  o.nan_every_n = 6;
  const FaultInjectionReport r = InjectFaults(o, &d);
  EXPECT_EQ(r.nan_samples, 3u);  // positions 6, 12, 18
  for (int i = 0; i < 20; ++i) {
    const bool nan = (i + 1) % 6 == 0;
    EXPECT_EQ(std::isnan(d.imu[i].gyro.x()), nan) << i;
    EXPECT_EQ(std::isnan(d.imu[i].gyro.z()), nan) << i;
    EXPECT_TRUE(d.imu[i].accel.allFinite()) << i;
    EXPECT_EQ(d.imu[i].t_ns, 1000 * kMs + i * 10 * kMs) << i;
  }
  for (const JointSample& s : d.joints) EXPECT_TRUE(s.q.allFinite());
}

TEST(FaultInjectionTest, AllFaultsTogetherComposeInTheDocumentedOrder) {
  Dataset d = SmallDataset();
  FaultInjectionOptions o;
  o.imu_dropout_start_s = 0.0;
  o.imu_dropout_duration_s = 0.02;  // removes imu 0, 1
  o.nan_every_n = 9;                // on the 18 left: positions 9, 18 (imu 10, 19)
  o.encoder_jump_time_s = 0.0;
  o.encoder_jump_joint = 0;
  o.encoder_jump_rad = -0.1;
  o.swap_every_n = 10;       // imu (10,11) of 18; joints (10, -) none
  o.duplicate_every_n = 18;  // imu position 18; joints none
  const FaultInjectionReport r = InjectFaults(o, &d);
  EXPECT_EQ(r.imu_removed, 2u);
  EXPECT_EQ(r.nan_samples, 2u);
  EXPECT_TRUE(r.encoder_jump);
  EXPECT_EQ(r.swapped, 1u);
  EXPECT_EQ(r.duplicated, 1u);
  ASSERT_EQ(d.imu.size(), 19u);
  EXPECT_EQ(d.imu[0].gyro.x(), 2);
  EXPECT_TRUE(std::isnan(d.imu[8].gyro.x()));  // imu 10 (NaN), still before the swap
  EXPECT_EQ(d.imu[9].gyro.x(), 12);            // swapped with imu 11
  EXPECT_EQ(d.imu[10].gyro.x(), 11);
  EXPECT_TRUE(std::isnan(d.imu[17].gyro.x()));  // imu 19, duplicated
  EXPECT_TRUE(std::isnan(d.imu[18].gyro.x()));
  EXPECT_EQ(d.imu[17].t_ns, d.imu[18].t_ns);
  EXPECT_DOUBLE_EQ(d.joints[0].q[0], -0.1);
  EXPECT_FALSE(r.Describe().empty());
  EXPECT_NE(r.Describe().find("2 NaN"), std::string::npos) << r.Describe();
}

TEST(FaultInjectionTest, IsValidRejectsBadOptions) {
  std::string error;
  EXPECT_TRUE(FaultInjectionOptions().IsValid(&error));
  EXPECT_TRUE(FaultInjectionOptions().IsValid(nullptr));

  auto rejects = [](auto change) {
    FaultInjectionOptions o;
    change(o);
    std::string why;
    const bool valid = o.IsValid(&why);
    return !valid && !why.empty();
  };
  EXPECT_TRUE(rejects([](FaultInjectionOptions& o) { o.imu_dropout_start_s = -1.0; }));
  EXPECT_TRUE(rejects([](FaultInjectionOptions& o) { o.imu_dropout_start_s = std::nan(""); }));
  EXPECT_TRUE(rejects([](FaultInjectionOptions& o) { o.imu_dropout_duration_s = -0.1; }));
  EXPECT_TRUE(rejects([](FaultInjectionOptions& o) { o.imu_dropout_duration_s = INFINITY; }));
  EXPECT_TRUE(rejects([](FaultInjectionOptions& o) { o.duplicate_every_n = -1; }));
  EXPECT_TRUE(rejects([](FaultInjectionOptions& o) { o.swap_every_n = -2; }));
  EXPECT_TRUE(rejects([](FaultInjectionOptions& o) { o.swap_every_n = 1; }));
  EXPECT_TRUE(rejects([](FaultInjectionOptions& o) { o.nan_every_n = -3; }));
  EXPECT_TRUE(rejects([](FaultInjectionOptions& o) { o.encoder_jump_time_s = -1.0; }));
  EXPECT_TRUE(rejects([](FaultInjectionOptions& o) { o.encoder_jump_joint = -1; }));
  EXPECT_TRUE(rejects([](FaultInjectionOptions& o) { o.encoder_jump_rad = std::nan(""); }));

  Dataset d = SmallDataset();
  FaultInjectionOptions bad;
  bad.swap_every_n = 1;
  EXPECT_THROW(InjectFaults(bad, &d), std::invalid_argument);
  EXPECT_THROW(InjectFaults(FaultInjectionOptions(), nullptr), std::invalid_argument);
  FaultInjectionOptions joint;
  joint.encoder_jump_rad = 0.1;
  joint.encoder_jump_joint = 2;  // only joints 0 and 1
  EXPECT_THROW(InjectFaults(joint, &d), std::invalid_argument);
  EXPECT_EQ(d.imu.size(), 20u);  // a refused injection leaves the dataset alone
}

}  // namespace
}  // namespace freedog
