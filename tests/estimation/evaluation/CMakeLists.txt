# Tests of freedog::evaluation: trajectory metrics against hand computations, the plotter,
# the benchmark runner and its report.
freedog_add_test(evaluation_metrics_test
  SOURCES trajectory_metrics_test.cc
  DEPS freedog::evaluation)

freedog_add_test(evaluation_plot_test
  SOURCES line_plot_test.cc
  DEPS freedog::evaluation)

freedog_add_test(evaluation_benchmark_test
  SOURCES benchmark_run_test.cc
  DEPS freedog::evaluation freedog::estimation)
