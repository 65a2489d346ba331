// CompareDatasets must see a one-ulp change anywhere, or the lossless round-trip tests that
// rely on it would pass on a lossy writer.
#include <cmath>

#include <gtest/gtest.h>

#include "datasets/dataset_compare.h"
#include "datasets/example_dataset.h"

namespace freedog {
namespace {

Dataset Example() { return MakeExampleDataset(LittleDogJointNames(), LittleDogFootNames(), 0.2, 3); }

TEST(CompareDatasetsTest, IdenticalDatasetsHaveNoDifferences) {
  EXPECT_TRUE(CompareDatasets(Example(), Example()).empty());
}

TEST(CompareDatasetsTest, FindsOneUlpChangeAndNamesTheField) {
  const Dataset a = Example();
  Dataset b = a;
  b.imu[3].accel.z() = std::nextafter(b.imu[3].accel.z(), 1e9);
  const std::vector<std::string> differences = CompareDatasets(a, b);
  ASSERT_EQ(differences.size(), 1u);
  EXPECT_EQ(differences[0].rfind("imu[3].accel[2]:", 0), 0u) << differences[0];
}

TEST(CompareDatasetsTest, FindsMissingSampleTruthChangeAndNameChange) {
  const Dataset a = Example();
  Dataset b = a;
  b.mocap.pop_back();
  b.truth.contacts[1].contact[2] = !b.truth.contacts[1].contact[2];
  b.joint_names[0] = "front_left_roll";
  const std::vector<std::string> differences = CompareDatasets(a, b);
  ASSERT_EQ(differences.size(), 3u);
}

TEST(CompareDatasetsTest, FindsArrivalTimeDifferences) {
  const Dataset a = Example();
  Dataset b = a;
  b.frames[2].t_arrival_ns = b.frames[2].t_ns + 1000;
  ASSERT_EQ(CompareDatasets(a, b).size(), 1u);  // present vs absent
  Dataset c = b;
  *c.frames[2].t_arrival_ns += 1;
  const std::vector<std::string> differences = CompareDatasets(b, c);
  ASSERT_EQ(differences.size(), 1u);
  EXPECT_EQ(differences[0].rfind("frames[2].t_arrival_ns:", 0), 0u) << differences[0];
}

TEST(CompareDatasetsTest, StopsAtTheRequestedNumberOfDifferences) {
  const Dataset a = Example();
  Dataset b = a;
  for (auto& s : b.joints) s.q.array() += 1.0;
  EXPECT_EQ(CompareDatasets(a, b, 5).size(), 5u);
}

}  // namespace
}  // namespace freedog
