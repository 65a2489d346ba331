// The dataset/robot boundary: columns in any order map to the robot's, once.
#include "datasets/robot_order.h"

#include <algorithm>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "datasets/dataset_compare.h"
#include "datasets/dataset_error.h"
#include "datasets/example_dataset.h"

namespace freedog {
namespace {

// The example dataset with its joints listed hind legs first and reversed within each leg,
// its feet reversed, and one extra joint the robot does not have.
Dataset Shuffled(const Dataset& in) {
  const int n = static_cast<int>(in.joint_names.size());
  std::vector<int> order;  // new column -> old column
  for (int c = n - 1; c >= 0; --c) order.push_back(c);
  Dataset out = in;
  out.joint_names.clear();
  for (int c : order) out.joint_names.push_back(in.joint_names[static_cast<size_t>(c)]);
  out.joint_names.push_back("tail");
  for (size_t s = 0; s < in.joints.size(); ++s) {
    auto reorder = [&](const Eigen::VectorXd& v) {
      if (v.size() == 0) return v;
      Eigen::VectorXd r(n + 1);
      for (int i = 0; i < n; ++i) r[i] = v[order[static_cast<size_t>(i)]];
      r[n] = 123.0;
      return r;
    };
    out.joints[s].q = reorder(in.joints[s].q);
    out.joints[s].dq = reorder(in.joints[s].dq);
    out.joints[s].tau = reorder(in.joints[s].tau);
  }
  std::reverse(out.foot_names.begin(), out.foot_names.end());
  for (FootForceSample& f : out.feet) f.force.reverseInPlace();
  for (ContactSample& c : out.truth.contacts) {
    std::reverse(c.contact.begin(), c.contact.end());
    c.slip_m.reverseInPlace();
  }
  return out;
}

TEST(RobotOrder, ShuffledColumnsMapBackExactly) {
  const RobotModel robot = RobotModel::LittleDog();
  const Dataset original = MakeExampleDataset(LittleDogJointNames(), LittleDogFootNames(), 1.0, 4);
  ASSERT_TRUE(InRobotOrder(original, robot)) << "the example is written in the robot's order";
  Dataset shuffled = Shuffled(original);
  EXPECT_FALSE(InRobotOrder(shuffled, robot));
  MapToRobotOrder(robot, &shuffled);
  EXPECT_TRUE(InRobotOrder(shuffled, robot));
  // Every value back where it was, bit for bit (the extra joint dropped).
  const std::vector<std::string> differences = CompareDatasets(original, shuffled);
  EXPECT_TRUE(differences.empty()) << differences.front();
}

TEST(RobotOrder, AMissingFootReadsNaNAndAMissingJointIsAnError) {
  const RobotModel robot = RobotModel::LittleDog();
  Dataset d = MakeExampleDataset(LittleDogJointNames(), LittleDogFootNames(), 0.5, 5);
  // Drop the first foot's column (a robot with three force sensors).
  d.foot_names.erase(d.foot_names.begin());
  for (FootForceSample& f : d.feet) f.force = Eigen::VectorXd(f.force.tail(3));
  for (ContactSample& c : d.truth.contacts) {
    c.contact.erase(c.contact.begin());
    c.slip_m = Eigen::VectorXd(c.slip_m.tail(3));
  }
  const double second_foot = d.feet.front().force[0];
  MapToRobotOrder(robot, &d);
  ASSERT_EQ(d.feet.front().force.size(), 4);
  EXPECT_TRUE(std::isnan(d.feet.front().force[0]));
  EXPECT_EQ(d.feet.front().force[1], second_foot);

  Dataset no_knee = MakeExampleDataset(LittleDogJointNames(), LittleDogFootNames(), 0.5, 6);
  no_knee.joint_names[2] = "fl_knee";  // not the robot's name for it
  try {
    MapToRobotOrder(robot, &no_knee);
    FAIL() << "a dataset without one of the robot's joints must be refused";
  } catch (const DatasetError& e) {
    EXPECT_EQ(e.file(), "joints.csv");
    EXPECT_NE(std::string(e.what()).find("fl_k"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace freedog
