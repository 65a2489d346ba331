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

# PNG encoding of camera frames: the dataset writer's encoder against libspng and libdeflate
# (scripts/install-deps.sh installs both; they are used nowhere else).
freedog_add_benchmark(bench_png DEPS freedog::sim_render freedog::sim freedog::datasets)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SPNG REQUIRED IMPORTED_TARGET spng)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
target_link_libraries(bench_png PRIVATE PkgConfig::SPNG PkgConfig::LIBDEFLATE)
target_compile_definitions(bench_png PRIVATE FREEDOG_BENCH_SPNG FREEDOG_BENCH_LIBDEFLATE)
