#include "estimation/odometry/joint_force_pairing.h"

#include <vector>

#include <gtest/gtest.h>

namespace freedog {
namespace {

JointSample Joints(int64_t t) {
  JointSample j;
  j.t_ns = t;
  return j;
}

FootForceSample Force(int64_t t) {
  FootForceSample f;
  f.t_ns = t;
  return f;
}

TEST(JointForcePairingTest, TickWaitsForItsForceSampleOrTheNextTick) {
  JointForcePairing pairing;
  std::optional<JointSample> overdue, ready;
  // No force stream seen yet: the tick goes at once.
  EXPECT_EQ(pairing.AddJoints(Joints(10), &overdue, &ready), JointForcePairing::Verdict::kAccepted);
  ASSERT_TRUE(ready);
  EXPECT_EQ(ready->t_ns, 10);
  EXPECT_FALSE(pairing.AddForce(Force(10)));
  // From now on a tick waits for the force sample with its stamp...
  EXPECT_EQ(pairing.AddJoints(Joints(20), &overdue, &ready), JointForcePairing::Verdict::kAccepted);
  EXPECT_FALSE(ready);
  std::optional<JointSample> paired = pairing.AddForce(Force(20));
  ASSERT_TRUE(paired);
  EXPECT_EQ(paired->t_ns, 20);
  EXPECT_EQ(pairing.latest_force()->t_ns, 20);
  // ...and goes with the next tick when its sample never comes.
  pairing.AddJoints(Joints(30), &overdue, &ready);
  pairing.AddJoints(Joints(40), &overdue, &ready);
  ASSERT_TRUE(overdue);
  EXPECT_EQ(overdue->t_ns, 30);
  std::optional<JointSample> last = pairing.Flush();
  ASSERT_TRUE(last);
  EXPECT_EQ(last->t_ns, 40);
}

TEST(JointForcePairingTest, RefusesRepeatedAndOlderStamps) {
  JointForcePairing pairing(false);
  std::optional<JointSample> overdue, ready;
  pairing.AddJoints(Joints(10), &overdue, &ready);
  EXPECT_EQ(pairing.AddJoints(Joints(10), &overdue, &ready), JointForcePairing::Verdict::kRepeatedStamp);
  EXPECT_FALSE(ready);
  EXPECT_EQ(pairing.AddJoints(Joints(5), &overdue, &ready), JointForcePairing::Verdict::kOutOfOrder);
  EXPECT_FALSE(ready);
  EXPECT_EQ(pairing.AddJoints(Joints(11), &overdue, &ready), JointForcePairing::Verdict::kAccepted);
  EXPECT_TRUE(ready);
}

// The callback form hands over the overdue tick first, then the new one; a refused sample
// still releases the tick that was waiting (its force sample can no longer come first).
TEST(JointForcePairingTest, CallbackGetsTheTicksInOrder) {
  JointForcePairing pairing(true);
  std::vector<int64_t> processed;
  const auto process = [&](const JointSample& tick) { processed.push_back(tick.t_ns); };
  pairing.AddForce(Force(0));
  EXPECT_EQ(pairing.AddJoints(Joints(10), process), JointForcePairing::Verdict::kAccepted);
  EXPECT_TRUE(processed.empty());  // waits for its force sample
  EXPECT_EQ(pairing.AddJoints(Joints(10), process), JointForcePairing::Verdict::kRepeatedStamp);
  EXPECT_EQ(processed, std::vector<int64_t>({10}));
  JointForcePairing no_wait(false);
  processed.clear();
  EXPECT_EQ(no_wait.AddJoints(Joints(20), process), JointForcePairing::Verdict::kAccepted);
  EXPECT_EQ(processed, std::vector<int64_t>({20}));
}

}  // namespace
}  // namespace freedog
