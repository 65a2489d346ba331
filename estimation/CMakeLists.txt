# freedog::estimation — trajectory metrics, the benchmark, and the factor graph on Ceres
# (state blocks, IMU preintegration, leg-kinematics factors, marginalisation, the
# sliding-window and batch estimators).
freedog_add_library(estimation
  SOURCES
    attitude_factor.cc
    benchmark_report.cc
    benchmark_run.cc
    contact_cues.cc
    estimator_registry.cc
    fused_leg_imu_estimator.cc
    imu_factor.cc
    imu_front_end.cc
    imu_preintegration.cc
    joint_force_pairing.cc
    leg_front_end.cc
    leg_kinematics_factor.cc
    leg_velocity_factor.cc
    leg_odometry_estimator.cc
    line_plot.cc
    marginalization.cc
    prior_factors.cc
    sliding_window_smoother.cc
    state_blocks.cc
    trajectory_metrics.cc
  DEPS
    freedog::kinematics
    freedog::datasets
    Eigen3::Eigen
    Ceres::ceres
    ${OpenCV_LIBS}
)
