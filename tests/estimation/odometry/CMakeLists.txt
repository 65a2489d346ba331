# Tests of freedog::odometry: the three models on the rigid synthetic crawl (synthetic_crawl.h),
# their sensor corrections, contact and slip detection, and the Estimator on simulated walks.
freedog_add_test(odometry_models_test
  SOURCES synthetic_crawl.cc joint_velocity_filter_test.cc naive_odometry_test.cc
          rolling_contact_odometry_test.cc kinodynamic_odometry_test.cc odometry_bad_input_test.cc
          backlash_compensation_test.cc
          backlash_flank_tracker_test.cc
  DEPS freedog::odometry)

freedog_add_test(odometry_contact_test
  SOURCES synthetic_crawl.cc contact_detection_test.cc slip_detection_test.cc joint_force_pairing_test.cc
  DEPS freedog::odometry)

freedog_add_test(odometry_estimator_test
  SOURCES leg_odometry_estimator_test.cc
  DEPS freedog::estimation freedog::evaluation freedog::sim)
