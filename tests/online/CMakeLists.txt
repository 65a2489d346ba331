find_package(PkgConfig REQUIRED)
pkg_check_modules(ZMQ REQUIRED IMPORTED_TARGET libzmq)

# The wire codec's checks and the estimator process apart from its sockets.
freedog_add_test(online_process_test
  SOURCES sensor_codec_test.cc estimator_process_test.cc
  DEPS freedog::online freedog::evaluation freedog::sim)

# freedog-estimator and freedog-replay as processes, through ZeroMQ.
freedog_add_test(online_transport_test
  SOURCES transport_test.cc
  DEPS freedog::online freedog::evaluation freedog::sim PkgConfig::ZMQ)
target_compile_definitions(online_transport_test PRIVATE
  FREEDOG_ESTIMATOR_BIN="$<TARGET_FILE:freedog-estimator>" FREEDOG_REPLAY_BIN="$<TARGET_FILE:freedog-replay>")
add_dependencies(online_transport_test freedog-estimator freedog-replay)

# The Python example subscriber (python3-zmq, python3-protobuf) against the processes.
add_test(NAME Online.PythonExampleSubscriber
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python_example_test.sh $<TARGET_FILE_DIR:freedog-estimator> ${PROJECT_SOURCE_DIR})

# The libFuzzer harnesses (fuzz/, built with clang by scripts/fuzz.sh) re-run over their
# committed corpora: every input a fuzzing run kept, and the regressions of what it found.
add_test(NAME Fuzz.CorporaStillPass COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/fuzz.sh 0)
set_tests_properties(Fuzz.CorporaStillPass PROPERTIES ENVIRONMENT "FUZZ_BUILD_DIR=${CMAKE_BINARY_DIR}/fuzz" TIMEOUT 600)

# The Foxglove live view with a real client (node, @foxglove/ws-protocol from the lockfile).
add_test(NAME Online.FoxgloveLiveViewWithARealClient
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/foxglove_live_view_test.sh $<TARGET_FILE_DIR:freedog-estimator> ${PROJECT_SOURCE_DIR})
