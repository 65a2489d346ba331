# Tests of freedog::kinematics. Ceres is needed only here, to push ceres::Jet through the
# templated kinematics.
find_package(Ceres REQUIRED)

freedog_add_test(kinematics_rotation_test
  SOURCES rotation_test.cc rigid_transform_test.cc
  DEPS freedog::kinematics)

freedog_add_test(kinematics_leg_test
  SOURCES leg_kinematics_test.cc leg_ik_test.cc foot_contact_test.cc rotation_jet_test.cc
  DEPS freedog::kinematics Ceres::ceres)

freedog_add_test(kinematics_robot_model_test
  SOURCES robot_model_test.cc backlash_compensation_test.cc
  DEPS freedog::kinematics)

freedog_add_test(kinematics_odometry_test
  SOURCES synthetic_crawl.cc rigid_registration_test.cc ground_plane_test.cc joint_velocity_filter_test.cc
          naive_odometry_test.cc rolling_contact_odometry_test.cc kinodynamic_odometry_test.cc
          odometry_bad_input_test.cc
  DEPS freedog::kinematics)

freedog_add_test(kinematics_contact_test
  SOURCES synthetic_crawl.cc contact_detection_test.cc slip_detection_test.cc
  DEPS freedog::kinematics)
