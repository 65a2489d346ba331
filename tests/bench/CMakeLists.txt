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
freedog_add_benchmark(bench_estimator DEPS freedog::estimation freedog::sim)

# PNG encoding of camera frames: the dataset writer's encoder against libspng and libdeflate,
# each compared only when its development package (libspng-dev, libdeflate-dev) is installed.
freedog_add_benchmark(bench_png DEPS freedog::sim_render freedog::sim freedog::datasets)
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(SPNG QUIET IMPORTED_TARGET spng)
  pkg_check_modules(LIBDEFLATE QUIET IMPORTED_TARGET libdeflate)
endif()
if(SPNG_FOUND)
  target_link_libraries(bench_png PRIVATE PkgConfig::SPNG)
  target_compile_definitions(bench_png PRIVATE FREEDOG_BENCH_SPNG)
endif()
if(LIBDEFLATE_FOUND)
  target_link_libraries(bench_png PRIVATE PkgConfig::LIBDEFLATE)
  target_compile_definitions(bench_png PRIVATE FREEDOG_BENCH_LIBDEFLATE)
endif()
