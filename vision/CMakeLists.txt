# freedog::vision — the camera model (pinhole + radtan, OpenCV-compatible, templated for
# Ceres), chessboard detection and intrinsic calibration (§5.2.2), the coloured-band markers
# of §5.4.1 and AprilTags behind one detector interface, marker pose (§5.4.2) and LK tracking.
# video: pyramidal LK (marker_tracker.h); aruco: only so that bench_vision can time OpenCV's
# aruco detector against ours on the same frames.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d video aruco)
# AprilTag families behind the common marker interface (apriltag_detector.h).
find_package(apriltag REQUIRED)

freedog_add_library(vision
  SOURCES
    camera_model.cc
    chessboard_detector.cc
    intrinsic_calibration.cc
    marker_detection.cc
    marker_pose.cc
    marker_tracker.cc
    apriltag_detector.cc
    ground_rectification.cc
    ground_mosaic.cc
    line_follower.cc
    color_band_marker.cc
    color_band_detector.cc
    color_band_corners.cc
    corner_covariance.cc
  DEPS
    freedog::kinematics
    ${OpenCV_LIBS}
    apriltag::apriltag
    Eigen3::Eigen
    yaml-cpp  # the marker library files (color_band_marker.cc)
    Ceres::ceres  # ceres::TinySolver in the marker-wide corner refinement (color_band_corners.cc)
)
