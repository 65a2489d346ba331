// The common result and interface of every fiducial detector (the coloured-band markers of
// §5.4.1, AprilTags): an id and ordered image corners paired with their 3-D positions in the
// marker frame, which is all marker pose estimation (§5.4.2, marker_pose.h), the LK tracker
// (marker_tracker.h) and the estimator's reprojection residuals need.
#ifndef FREEDOG_VISION_MARKER_DETECTION_H_
#define FREEDOG_VISION_MARKER_DETECTION_H_

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace freedog {

struct MarkerDetection {
  int id = -1;
  // Which detector produced it ("color_band", "tag36h11", "tagStandard41h12"): ids are only
  // unique within a family.
  std::string family;
  // Image corners [px, OpenCV convention: pixel centres at integer coordinates], in the
  // family's fixed order, parallel to corners_marker.
  std::vector<cv::Point2f> corners;
  // The same corners in the marker frame M [m] (z = 0 on the printed face, z out of it).
  std::vector<Eigen::Vector3d> corners_marker;
  // The covariance of each corner [px²], parallel to corners: Förstner's operator on the image
  // about it (corner_covariance.h). Empty when the detections did not come from an image.
  std::vector<Eigen::Matrix2d> corner_covariances;
  // RMS distance [px] of the corners from the best plane-to-image homography through them:
  // how coherently they frame a planar marker (0 for a perfect one).
  double homography_rms_px = 0.0;
};

class MarkerDetector {
 public:
  virtual ~MarkerDetector() = default;
  // All markers found in an 8-bit image (CV_8UC3 BGR, or CV_8UC1 where the family allows).
  // Throws std::invalid_argument with a message naming the problem for an empty image or an
  // unsupported type. No marker found is not an error: the result is empty.
  virtual std::vector<MarkerDetection> Detect(const cv::Mat& image) const = 0;
  virtual std::string family() const = 0;
};

// Reads an image for detection; throws std::runtime_error "cannot read image '<path>'" when
// the file is missing or not a decodable image (cv::imread only returns an empty matrix).
cv::Mat ReadImageForDetection(const std::string& path);

// RMS [px] of `image_points` from the least-squares homography mapping the x-y coordinates
// of `marker_points` onto them (needs >= 4 points; returns infinity otherwise). `scale`
// multiplies the residuals (e.g. fx when the image points are normalised coordinates).
double HomographyRms(const std::vector<Eigen::Vector3d>& marker_points,
                     const std::vector<cv::Point2f>& image_points, double scale = 1.0);

}  // namespace freedog

#endif  // FREEDOG_VISION_MARKER_DETECTION_H_
