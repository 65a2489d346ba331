freedog_add_test(estimation_metrics_test
  SOURCES trajectory_metrics_test.cc
  DEPS freedog::estimation)

freedog_add_test(estimation_plot_test
  SOURCES line_plot_test.cc
  DEPS freedog::estimation)

freedog_add_test(estimation_benchmark_test
  SOURCES benchmark_run_test.cc
  DEPS freedog::estimation)
