freedog_add_test(estimation_metrics_test
  SOURCES trajectory_metrics_test.cc
  DEPS freedog::estimation)

freedog_add_test(estimation_plot_test
  SOURCES line_plot_test.cc
  DEPS freedog::estimation)

freedog_add_test(estimation_benchmark_test
  SOURCES benchmark_run_test.cc
  DEPS freedog::estimation)

if(TARGET freedog::sim)
  freedog_add_test(estimation_leg_odometry_test
    SOURCES leg_odometry_estimator_test.cc
    DEPS freedog::estimation freedog::sim)
endif()

freedog_add_test(estimation_state_blocks_test
  SOURCES state_blocks_test.cc
  DEPS freedog::estimation)

freedog_add_test(estimation_marginalization_test
  SOURCES marginalization_test.cc
  DEPS freedog::estimation)

freedog_add_test(estimation_imu_test
  SOURCES imu_preintegration_test.cc imu_factor_test.cc
  DEPS freedog::estimation)

freedog_add_test(estimation_factors_test
  SOURCES leg_kinematics_factor_test.cc leg_velocity_factor_test.cc attitude_factor_test.cc joint_force_pairing_test.cc
  DEPS freedog::estimation)

if(TARGET freedog::sim)
  freedog_add_test(estimation_fused_faults_test
    SOURCES fused_faults_test.cc
    DEPS freedog::estimation freedog::sim)
endif()

if(TARGET freedog::sim)
  freedog_add_test(estimation_fused_test
    SOURCES fused_leg_imu_estimator_test.cc
    DEPS freedog::estimation freedog::sim)
  freedog_add_test(estimation_fused_synthetic_test
    SOURCES fused_synthetic_test.cc ../kinematics/synthetic_crawl.cc
    DEPS freedog::estimation freedog::sim)
endif()

freedog_add_test(estimation_smoother_test
  SOURCES sliding_window_smoother_test.cc
  DEPS freedog::estimation)

freedog_add_test(estimation_front_ends_test
  SOURCES imu_front_end_test.cc leg_front_end_test.cc
  DEPS freedog::estimation)
