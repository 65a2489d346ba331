# End-to-end runs of the executables, as a user calls them.
set(_apps_tmp ${CMAKE_BINARY_DIR}/tests/apps_tmp)

# The example dataset must survive its own write/read round trip bit for bit; the command
# exits non-zero and lists the differences otherwise.
add_test(NAME app_inspect_example_round_trip
  COMMAND freedog-inspect example --out ${_apps_tmp}/example --seconds 1 --seed 3 --force)
add_test(NAME app_inspect_robot COMMAND freedog-inspect robot)
set_tests_properties(app_inspect_robot PROPERTIES
  PASS_REGULAR_EXPRESSION "legs 4, joints 12")
# A folder that is not a dataset: non-zero exit with a message naming it.
add_test(NAME app_inspect_rejects_missing_dataset
  COMMAND freedog-inspect dataset ${_apps_tmp}/no_such_dataset)
set_tests_properties(app_inspect_rejects_missing_dataset PROPERTIES WILL_FAIL TRUE)

# A missing dataset: non-zero exit and no results.json, not even a partial one.
add_test(NAME app_bench_missing_dataset_writes_nothing
  COMMAND sh -c "rm -rf '${_apps_tmp}/bench_missing'; ! '$<TARGET_FILE:freedog-bench>' '${_apps_tmp}/no_such_dataset' --out '${_apps_tmp}/bench_missing' && test ! -e '${_apps_tmp}/bench_missing/results.json'")
# A malformed dataset (a non-numeric joint angle): the same.
add_test(NAME app_bench_malformed_dataset_writes_nothing
  COMMAND sh -c "rm -rf '${_apps_tmp}/bad_ds' '${_apps_tmp}/bench_bad' && '$<TARGET_FILE:freedog-inspect>' example --out '${_apps_tmp}/bad_ds' --seconds 1 >/dev/null && sed -i '3s/^\\([0-9]*\\),[^,]*/\\1,oops/' '${_apps_tmp}/bad_ds/joints.csv' && ! '$<TARGET_FILE:freedog-bench>' '${_apps_tmp}/bad_ds' --out '${_apps_tmp}/bench_bad' 2>'${_apps_tmp}/bench_bad.err' && grep -q 'joints.csv:3' '${_apps_tmp}/bench_bad.err' && test ! -e '${_apps_tmp}/bench_bad/results.json'")
# End to end on a 4-step simulated walk: every output file is there.
add_test(NAME app_bench_scenario_end_to_end
  COMMAND sh -c "rm -rf '${_apps_tmp}/bench_e2e' && '$<TARGET_FILE:freedog-bench>' --scenario walk_straight --seeds 0-1 --set steps=4 --out '${_apps_tmp}/bench_e2e' > /dev/null && test -s '${_apps_tmp}/bench_e2e/results.json' && test -s '${_apps_tmp}/bench_e2e/results.md' && test -s '${_apps_tmp}/bench_e2e/walk_straight_seed1/naive.tum' && test -s '${_apps_tmp}/bench_e2e/walk_straight_seed1/error.png'")

# Estimator options from the command line and a config file: an unknown key is refused with
# the valid keys listed and nothing written; a set option is recorded in results.json.
add_test(NAME app_bench_rejects_unknown_estimator_option
  COMMAND sh -c "rm -rf '${_apps_tmp}/bench_badopt'; ! '$<TARGET_FILE:freedog-bench>' --scenario walk_straight --set steps=2 --estimators naive --set estimator.naive.contact.force_onn=2 --out '${_apps_tmp}/bench_badopt' 2>'${_apps_tmp}/bench_badopt.err' && grep -q \"unknown option 'contact.force_onn'\" '${_apps_tmp}/bench_badopt.err' && grep -q 'contact.force_on_n' '${_apps_tmp}/bench_badopt.err' && test ! -e '${_apps_tmp}/bench_badopt/results.json'")
add_test(NAME app_bench_records_options_from_config
  COMMAND sh -c "rm -rf '${_apps_tmp}/bench_cfg' && mkdir -p '${_apps_tmp}' && printf 'scenario:\\n  steps: 2\\nestimator:\\n  fused_leg_imu:\\n    rolling_correction: false\\n    window: {window_nodes: 6}\\n' > '${_apps_tmp}/bench_cfg.yaml' && '$<TARGET_FILE:freedog-bench>' --scenario walk_straight --config '${_apps_tmp}/bench_cfg.yaml' --set estimator.fused_leg_imu.window.window_nodes=7 --estimators fused_leg_imu --no-plots --out '${_apps_tmp}/bench_cfg' > /dev/null && grep -q '\"rolling_correction\": false' '${_apps_tmp}/bench_cfg/results.json' && grep -q '\"window_nodes\": 7' '${_apps_tmp}/bench_cfg/results.json' && grep -q 'bench_cfg.yaml:5' '${_apps_tmp}/bench_cfg/results.json'")
add_test(NAME app_bench_lists_options COMMAND freedog-bench --list-options fused_leg_imu)
set_tests_properties(app_bench_lists_options PROPERTIES
  PASS_REGULAR_EXPRESSION "estimator.fused_leg_imu.window.window_nodes=10")

# --calibration: a calibration.yaml (what freedog-calibrate all writes, sigma map included)
# replaces the dataset's and is recorded in results.json; a malformed one is named with its
# field, and nothing is written.
add_test(NAME app_bench_reads_a_calibration_file
  COMMAND sh -c "rm -rf '${_apps_tmp}/cal_ds' '${_apps_tmp}/bench_cal' && '$<TARGET_FILE:freedog-inspect>' example --out '${_apps_tmp}/cal_ds' --seconds 1 >/dev/null && cp '${_apps_tmp}/cal_ds/calibration.yaml' '${_apps_tmp}/cal.yaml' && printf 'sigma:\\n  td_s: 0.0003\\n' >> '${_apps_tmp}/cal.yaml' && '$<TARGET_FILE:freedog-bench>' '${_apps_tmp}/cal_ds' --estimators naive --no-plots --calibration '${_apps_tmp}/cal.yaml' --out '${_apps_tmp}/bench_cal' > /dev/null 2>&1 && grep -q '\"calibration\": .*cal.yaml' '${_apps_tmp}/bench_cal/results.json'")
add_test(NAME app_bench_rejects_a_malformed_calibration_file
  COMMAND sh -c "rm -rf '${_apps_tmp}/cal_ds2' '${_apps_tmp}/bench_cal2' && '$<TARGET_FILE:freedog-inspect>' example --out '${_apps_tmp}/cal_ds2' --seconds 1 >/dev/null && printf 'sigma:\\n  td_s: -1\\n' > '${_apps_tmp}/bad_cal.yaml' && ! '$<TARGET_FILE:freedog-bench>' '${_apps_tmp}/cal_ds2' --estimators naive --no-plots --calibration '${_apps_tmp}/bad_cal.yaml' --out '${_apps_tmp}/bench_cal2' 2>'${_apps_tmp}/bench_cal2.err' && grep -q 'sigma.td_s' '${_apps_tmp}/bench_cal2.err' && test ! -e '${_apps_tmp}/bench_cal2/results.json'")
