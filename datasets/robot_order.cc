#include "datasets/robot_order.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "datasets/dataset_error.h"

namespace freedog {
namespace {

// Column of `names` holding each of `wanted`, -1 where there is none.
std::vector<int> Columns(const std::vector<std::string>& wanted, const std::vector<std::string>& names) {
  std::vector<int> column(wanted.size(), -1);
  for (size_t i = 0; i < wanted.size(); ++i) {
    for (size_t c = 0; c < names.size(); ++c) {
      if (names[c] == wanted[i]) column[i] = static_cast<int>(c);
    }
  }
  return column;
}

// values[column[i]] for each i; NaN where the column is missing. Empty stays empty (an
// optional dq_ or tau_ block the file does not have).
Eigen::VectorXd Pick(const Eigen::VectorXd& values, const std::vector<int>& column) {
  if (values.size() == 0) return values;
  Eigen::VectorXd out(static_cast<Eigen::Index>(column.size()));
  for (Eigen::Index i = 0; i < out.size(); ++i) {
    const int c = column[static_cast<size_t>(i)];
    out[i] = c >= 0 && c < values.size() ? values[c] : std::numeric_limits<double>::quiet_NaN();
  }
  return out;
}

}  // namespace

bool InRobotOrder(const Dataset& dataset, const RobotModel& robot) {
  return dataset.joint_names == robot.joint_names() &&
         (dataset.foot_names.empty() || dataset.foot_names == robot.foot_names());
}

void MapToRobotOrder(const RobotModel& robot, Dataset* dataset) {
  if (InRobotOrder(*dataset, robot)) return;
  const std::vector<int> joint_column = Columns(robot.joint_names(), dataset->joint_names);
  for (size_t i = 0; i < joint_column.size(); ++i) {
    if (joint_column[i] < 0) {
      throw DatasetError("joints.csv", 1, "q_" + robot.joint_names()[i],
                         "robot " + robot.name() + " has joint '" + robot.joint_names()[i] +
                             "', which the dataset does not record");
    }
  }
  for (JointSample& s : dataset->joints) {
    s.q = Pick(s.q, joint_column);
    s.dq = Pick(s.dq, joint_column);
    s.tau = Pick(s.tau, joint_column);
  }
  dataset->joint_names = robot.joint_names();
  if (dataset->foot_names.empty()) return;
  const std::vector<std::string>& legs = robot.foot_names();
  const std::vector<int> foot_column = Columns(legs, dataset->foot_names);
  for (FootForceSample& s : dataset->feet) s.force = Pick(s.force, foot_column);
  for (ContactSample& s : dataset->truth.contacts) {
    std::vector<bool> contact(legs.size(), false);
    for (size_t k = 0; k < legs.size(); ++k) {
      const int c = foot_column[k];
      if (c >= 0 && static_cast<size_t>(c) < s.contact.size()) contact[k] = s.contact[static_cast<size_t>(c)];
    }
    s.contact = std::move(contact);
    s.slip_m = Pick(s.slip_m, foot_column);
    if (s.roll_m.size() > 0) s.roll_m = Pick(s.roll_m, foot_column);
  }
  dataset->foot_names = legs;
}

}  // namespace freedog
