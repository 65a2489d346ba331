# freedog::evaluation — scoring estimators against a reference: trajectory metrics with the
# TUM benchmark's definitions, the benchmark runner (one estimator over one dataset, through
# the Estimator interface of estimation/estimator.h) and its report (results.json, Markdown,
# Fig. 4.5-style plots drawn with OpenCV).
freedog_add_library(evaluation
  SOURCES
    benchmark_report.cc
    benchmark_run.cc
    line_plot.cc
    trajectory_metrics.cc
  DEPS
    freedog::kinematics
    freedog::datasets
    Eigen3::Eigen
    nlohmann_json::nlohmann_json
    ${OpenCV_LIBS}
)
