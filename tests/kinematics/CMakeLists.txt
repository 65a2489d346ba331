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
  SOURCES robot_model_test.cc urdf_writer_test.cc
  DEPS freedog::kinematics)

freedog_add_test(kinematics_geometry_test
  SOURCES rigid_registration_test.cc ground_plane_test.cc
  DEPS freedog::kinematics)
