# The estimation layer: estimator.h (the interface every estimator implements), the
# odometry models below the factor graph (odometry/, freedog::odometry), the factor graph on
# Ceres here (freedog::estimation: state blocks, IMU preintegration, leg-kinematics,
# leg-velocity and attitude factors, priors, Schur marginalisation, the sliding-window and
# batch smoother, the fused estimator, the registry of every estimator by name), and the
# evaluation harness apart from it (evaluation/, freedog::evaluation), and the offline
# calibration estimates on poses (calibration/, freedog::calibration: hand-eye AX = XB, AX = ZB).
add_subdirectory(odometry)

freedog_add_library(estimation
  SOURCES
    attitude_factor.cc
    estimator_registry.cc
    first_estimate_jacobians.cc
    fused_leg_imu_estimator.cc
    camera_front_end.cc
    imu_factor.cc
    imu_front_end.cc
    imu_preintegration.cc
    leg_front_end.cc
    leg_kinematics_factor.cc
    leg_velocity_factor.cc
    marginalization.cc
    prior_factors.cc
    sliding_window_smoother.cc
    smooth_motion_factor.cc
    state_blocks.cc
    target_point_factor.cc
  DEPS
    freedog::vision
    freedog::odometry
    freedog::kinematics
    freedog::datasets
    Eigen3::Eigen
    Ceres::ceres
)

add_subdirectory(evaluation)
add_subdirectory(calibration)
