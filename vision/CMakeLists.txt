# freedog::vision — the camera model (pinhole + radtan, OpenCV-compatible, templated for
# Ceres), chessboard detection and intrinsic calibration (§5.2.2).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)

freedog_add_library(vision
  SOURCES
    camera_model.cc
    chessboard_detector.cc
    intrinsic_calibration.cc
  DEPS
    freedog::kinematics
    freedog::datasets
    ${OpenCV_LIBS}
    Eigen3::Eigen
)
