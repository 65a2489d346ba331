# Tests of the factor graph (freedog::estimation); odometry/ and evaluation/ hold those of
# the libraries beside it (calibration/ those of freedog::calibration).
add_subdirectory(odometry)
add_subdirectory(evaluation)
add_subdirectory(calibration)

freedog_add_test(estimation_state_blocks_test
  SOURCES state_blocks_test.cc
  DEPS freedog::estimation)

freedog_add_test(estimation_marginalization_test
  SOURCES marginalization_linear_test.cc marginalization_pose_test.cc marginalization_robust_test.cc
  DEPS freedog::estimation)

freedog_add_test(estimation_imu_test
  SOURCES imu_preintegration_test.cc imu_factor_test.cc
  DEPS freedog::estimation)

freedog_add_test(estimation_factors_test
  SOURCES leg_kinematics_factor_test.cc leg_velocity_factor_test.cc attitude_factor_test.cc
    target_point_factor_test.cc smooth_motion_factor_test.cc
  DEPS freedog::estimation)

freedog_add_test(estimation_registry_test
  SOURCES estimator_registry_test.cc
  DEPS freedog::estimation)

freedog_add_test(estimation_smoother_test
  SOURCES sliding_window_smoother_test.cc first_estimate_jacobians_test.cc
  DEPS freedog::estimation)

freedog_add_test(estimation_fused_test
  SOURCES fused_leg_imu_estimator_test.cc fused_markers_test.cc
  DEPS freedog::estimation freedog::evaluation freedog::sim)

freedog_add_test(estimation_fused_faults_test
  SOURCES fused_faults_test.cc
  DEPS freedog::estimation freedog::evaluation freedog::sim)

freedog_add_test(estimation_fused_synthetic_test
  SOURCES fused_synthetic_test.cc odometry/synthetic_crawl.cc
  DEPS freedog::estimation freedog::evaluation freedog::sim)

freedog_add_test(estimation_front_ends_test
  SOURCES imu_front_end_test.cc leg_front_end_test.cc camera_front_end_test.cc
  DEPS freedog::estimation)
