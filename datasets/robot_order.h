// The boundary between a recording and the estimators: a dataset's joint and foot columns
// mapped to the robot's order once, so that every estimator reads JointSample::q[i] as
// RobotModel::joint_names()[i] and FootForceSample::force[k] as leg k's foot, with no
// per-tick column lookup. Recordings of other tools list their columns in any order (and
// may carry joints the robot model does not have); the simulator already writes robot order.
#ifndef FREEDOG_DATASETS_ROBOT_ORDER_H_
#define FREEDOG_DATASETS_ROBOT_ORDER_H_

#include "datasets/dataset.h"
#include "kinematics/robot_model.h"

namespace freedog {

// True when joint_names are the robot's joint_names() and foot_names its foot_names() (or
// empty: a dataset without feet.csv and truth contacts).
bool InRobotOrder(const Dataset& dataset, const RobotModel& robot);

// Reorders joints.csv's q, dq and tau columns into the robot's joint order (joints the robot
// does not have are dropped) and the foot-force and truth-contact columns into its leg order
// (a foot the dataset lacks reads NaN force and no truth contact; estimators treat NaN as no
// reading). Throws DatasetError naming joints.csv and the first robot joint the dataset lacks.
void MapToRobotOrder(const RobotModel& robot, Dataset* dataset);

}  // namespace freedog

#endif  // FREEDOG_DATASETS_ROBOT_ORDER_H_
