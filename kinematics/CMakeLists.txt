# freedog::kinematics: rotations and rigid transforms, the robot model (URDF via urdfdom),
# leg forward kinematics, Jacobians, inverse kinematics and foot-contact geometry.
freedog_add_library(kinematics
  SOURCES
    leg_ik.cc
    leg_kinematics.cc
    robot_model.cc
  DEPS
    Eigen3::Eigen
    urdfdom::urdfdom_model
)

# Where RobotModel::LittleDog() finds datasets/robots/littledog.urdf when the environment
# variable FREEDOG_DATA_DIR is not set. Private: other modules define their own lookups.
target_compile_definitions(freedog_kinematics PRIVATE FREEDOG_DATA_DIR="${FREEDOG_DATA_DIR}")
