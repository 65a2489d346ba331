# freedog::calibration — offline calibration estimates on poses: hand-eye AX = XB and
# AX = ZB (closed forms + Ceres refinement) and readers for the pose lists they take.
freedog_add_library(calibration
  SOURCES
    hand_eye.cc
    hand_eye_io.cc
  DEPS
    freedog::datasets
    freedog::kinematics
    Eigen3::Eigen
    Ceres::ceres
)
