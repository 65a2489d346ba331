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

# Leg odometry (§4.1-4.3), rigid registration, ground plane, contact and slip detection.
target_sources(freedog_kinematics PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/backlash_compensation.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/contact_detection.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/ground_plane.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/joint_velocity_filter.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/kinodynamic_chain_solver.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/kinodynamic_odometry.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/leg_odometry.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/leg_odometry_input_check.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/naive_odometry.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/rigid_registration.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/rolling_contact_odometry.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/slip_detection.cc
)
