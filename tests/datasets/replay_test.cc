#include "datasets/replay.h"

#include <set>

#include <gtest/gtest.h>

#include "datasets/example_dataset.h"

namespace freedog {
namespace {

TEST(DatasetReplayTest, YieldsEveryMeasurementOnceInTimeOrderWithTieOrder) {
  const Dataset d = MakeExampleDataset(LittleDogJointNames(), LittleDogFootNames(), 0.5, 11);
  const size_t total = d.imu.size() + d.joints.size() + d.feet.size() + d.mocap.size() + d.frames.size();
  DatasetReplay replay(d);
  EXPECT_EQ(replay.size(), total);

  std::set<const void*> seen;
  std::array<size_t, 5> per_stream{};
  Measurement m;
  int64_t last_t = INT64_MIN;
  size_t last_index = 0;
  size_t ties = 0;
  while (replay.Next(&m)) {
    const int64_t t = MeasurementTime(m);
    ASSERT_GE(t, last_t) << "time order";
    if (t == last_t) {
      // Tie order: imu(0) < joints(1) < feet(2) < mocap(3) < camera(4); equal index is
      // allowed for mocap rows of several objects at one stamp.
      ASSERT_GE(m.index(), last_index) << "tie order at t=" << t;
      ++ties;
    }
    last_t = t;
    last_index = m.index();
    ++per_stream[m.index()];
    EXPECT_TRUE(seen.insert(std::visit([](const auto* p) -> const void* { return p; }, m)).second)
        << "each measurement once";
  }
  EXPECT_EQ(seen.size(), total);
  EXPECT_EQ(per_stream[0], d.imu.size());
  EXPECT_EQ(per_stream[1], d.joints.size());
  EXPECT_EQ(per_stream[2], d.feet.size());
  EXPECT_EQ(per_stream[3], d.mocap.size());
  EXPECT_EQ(per_stream[4], d.frames.size());
  // The example shares stamps across streams on purpose; without ties the order check
  // above would be vacuous.
  EXPECT_GT(ties, d.frames.size());
  EXPECT_EQ(replay.position(), total);

  // At the first stamp all five streams have a sample: they come out in tie order.
  replay.Reset();
  std::vector<size_t> first_indices;
  while (replay.Next(&m) && MeasurementTime(m) == d.imu.front().t_ns) {
    first_indices.push_back(m.index());
  }
  // imu, joints, feet, mocap body, mocap board, camera.
  EXPECT_EQ(first_indices, (std::vector<size_t>{0, 1, 2, 3, 3, 4}));
}

TEST(DatasetReplayTest, EmptyDatasetYieldsNothing) {
  const Dataset empty;
  DatasetReplay replay(empty);
  Measurement m;
  EXPECT_FALSE(replay.Next(&m));
  EXPECT_EQ(replay.size(), 0u);
}

}  // namespace
}  // namespace freedog
