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
