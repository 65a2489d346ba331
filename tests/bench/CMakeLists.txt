# Google Benchmark programs, built into build/bin/ and never run by ctest: the machines are
# shared and noisy, so performance is read from their medians, not asserted in unit tests.
function(freedog_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark)
endfunction()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench_sim.cc AND TARGET freedog::sim)
  freedog_add_benchmark(bench_sim DEPS freedog::sim freedog::datasets)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench_vision.cc AND TARGET freedog::vision)
  freedog_add_benchmark(bench_vision DEPS freedog::vision)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench_odometry.cc)
  freedog_add_benchmark(bench_odometry DEPS freedog::kinematics)
  target_sources(bench_odometry PRIVATE ${PROJECT_SOURCE_DIR}/tests/kinematics/synthetic_crawl.cc)
  target_include_directories(bench_odometry PRIVATE ${PROJECT_SOURCE_DIR}/tests/kinematics)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench_estimator.cc AND TARGET freedog::sim)
  freedog_add_benchmark(bench_estimator DEPS freedog::estimation freedog::sim)
endif()
