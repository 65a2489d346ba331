# freedog::odometry — the thesis's leg-odometry models (§4.1 naive, §4.2 rolling contact,
# §4.3 kinodynamic), the sensor corrections they rely on (backlash compensation §4.5, joint
# velocity filter and encoder flank-step filter), contact detection (foot force + kinematic
# cues), slip detection (§4.5), joint/force pairing, and the Estimator that runs a model on a
# measurement stream. Below the factor graph: the fused estimator's leg front end uses them.
freedog_add_library(odometry
  SOURCES
    backlash_compensation.cc
    backlash_flank_tracker.cc
    contact_cues.cc
    contact_detection.cc
    joint_force_pairing.cc
    joint_velocity_filter.cc
    kinodynamic_chain_solver.cc
    kinodynamic_odometry.cc
    leg_odometry.cc
    leg_odometry_estimator.cc
    leg_odometry_input_check.cc
    naive_odometry.cc
    rolling_contact_odometry.cc
    slip_detection.cc
  DEPS
    freedog::kinematics
    freedog::datasets
    Eigen3::Eigen
)
