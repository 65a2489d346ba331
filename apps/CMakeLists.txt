# The executables: thin command-line layers over the libraries (docs/architecture.md,
# "Executables").
function(freedog_add_app name source)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  add_executable(${name} ${source} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} CLI11::CLI11)
endfunction()

freedog_add_app(freedog-inspect freedog_inspect.cc
  DEPS freedog::kinematics freedog::datasets)

freedog_add_app(freedog-sim freedog_sim.cc
  DEPS freedog::sim freedog::datasets freedog::kinematics)

freedog_add_app(freedog-calibrate freedog_calibrate.cc calibrate_cli.cc calibrate_extrinsics.cc calibrate_latency.cc
  calibrate_all.cc
  DEPS freedog::vision freedog::calibration freedog::evaluation freedog::datasets freedog::kinematics)

freedog_add_app(freedog-bench freedog_bench.cc
  DEPS freedog::evaluation freedog::estimation freedog::sim freedog::datasets freedog::kinematics)

# The online process and its replay (ZeroMQ: libzmq through pkg-config, cppzmq's header).
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZMQ REQUIRED IMPORTED_TARGET libzmq)

freedog_add_app(freedog-estimator freedog_estimator.cc
  DEPS freedog::online freedog::evaluation freedog::estimation freedog::datasets freedog::kinematics PkgConfig::ZMQ)

freedog_add_app(freedog-replay freedog_replay.cc
  DEPS freedog::online freedog::datasets freedog::kinematics PkgConfig::ZMQ)
