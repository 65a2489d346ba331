# freedog::estimation — trajectory metrics, the benchmark, and the factor graph on Ceres
# (state blocks, IMU preintegration, leg-kinematics factors, marginalisation, the
# sliding-window and batch estimators).
freedog_add_library(estimation
  SOURCES
    benchmark_report.cc
    benchmark_run.cc
    estimator_registry.cc
    leg_odometry_estimator.cc
    line_plot.cc
    state_blocks.cc
    trajectory_metrics.cc
  DEPS
    freedog::kinematics
    freedog::datasets
    Eigen3::Eigen
    Ceres::ceres
    ${OpenCV_LIBS}
)
