# Google Benchmark programs, built into build/bin/ and never run by ctest: the machines are
# shared and noisy, so performance is read from their medians, not asserted in unit tests.
function(freedog_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark)
endfunction()

freedog_add_benchmark(bench_sim DEPS freedog::sim freedog::datasets)
freedog_add_benchmark(bench_vision DEPS freedog::vision)
freedog_add_benchmark(bench_odometry DEPS freedog::odometry)
target_sources(bench_odometry PRIVATE ${PROJECT_SOURCE_DIR}/tests/estimation/odometry/synthetic_crawl.cc)
freedog_add_benchmark(bench_estimator DEPS freedog::estimation freedog::evaluation freedog::sim)
freedog_add_benchmark(bench_marginalization DEPS freedog::estimation)
