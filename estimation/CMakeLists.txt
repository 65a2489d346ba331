# freedog::estimation — for now the trajectory metrics (ATE, RPE, drift); the factor graph
# on Ceres joins it later.
freedog_add_library(estimation
  SOURCES
    benchmark_report.cc
    benchmark_run.cc
    estimator_registry.cc
    leg_odometry_estimator.cc
    line_plot.cc
    trajectory_metrics.cc
  DEPS
    freedog::kinematics
    freedog::datasets
    Eigen3::Eigen
    ${OpenCV_LIBS}
)
