# freedog::kinematics — the robot and its geometry: rotations and rigid transforms, the robot
# model from URDF (urdfdom), forward kinematics, leg Jacobians, analytic leg IK, foot-sphere
# contact geometry, the ground plane under the feet and rigid point-set registration.
# Estimators built on them (odometry, contact and slip detection) live in estimation/.
freedog_add_library(kinematics
  SOURCES
    ground_plane.cc
    leg_ik.cc
    leg_kinematics.cc
    rigid_registration.cc
    robot_model.cc
    urdf_writer.cc
  DEPS
    Eigen3::Eigen
    urdfdom::urdfdom_model
)

# Where RobotModel::LittleDog() finds datasets/robots/littledog.urdf when the environment
# variable FREEDOG_DATA_DIR is not set. Private: other modules define their own lookups.
target_compile_definitions(freedog_kinematics PRIVATE FREEDOG_DATA_DIR="${FREEDOG_DATA_DIR}")
