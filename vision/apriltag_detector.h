// AprilTag detection (libapriltag 3, families tag36h11 and tagStandard41h12) behind the
// common marker interface (marker_detection.h), so that pose estimation, the LK tracker and
// the estimator treat AprilTags and the coloured-band markers of §5.4.1 alike.
//
// Marker frame M as for the coloured bands: origin at the tag centre, x right and y up as the
// tag is seen from the front (its printed bit pattern upright), z out of the face. Corners
// are the four corners of the tag's detection square (the outer edge of the black border for
// tag36h11, the edge between the inner white ring and the black ring for tagStandard41h12 —
// libapriltag's `width_at_border` cells), listed top-left, top-right, bottom-right,
// bottom-left like a band; `tag_size` is the side of that square.
#ifndef FREEDOG_VISION_APRILTAG_DETECTOR_H_
#define FREEDOG_VISION_APRILTAG_DETECTOR_H_

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vision/marker_detection.h"

namespace freedog {

enum class AprilTagFamily { kTag36h11, kTagStandard41h12 };

// "tag36h11", "tagStandard41h12".
std::string AprilTagFamilyName(AprilTagFamily family);
// The inverse; std::nullopt for any other name.
std::optional<AprilTagFamily> AprilTagFamilyFromName(const std::string& name);

struct AprilTagDetectorOptions {
  AprilTagFamily family = AprilTagFamily::kTag36h11;
  // Side of the detection square [m] (see the header comment).
  double tag_size = 0.1;
  // libapriltag's quad_decimate: 1 keeps full resolution (best corners); 2 is about 3x faster
  // with coarser quad candidates.
  double quad_decimate = 1.0;
  // Gaussian blur of the segmentation image [px]; 0 = none (sharp rendered or real images).
  double quad_sigma = 0.0;
  // Threads of libapriltag's worker pool.
  int num_threads = 1;
  // Snap quad edges to strong gradients (recommended, improves corners).
  bool refine_edges = true;
  // Conservative decoding: at most this many corrected bits, at least this decision margin.
  int max_hamming = 0;
  double min_decision_margin = 30.0;

  bool IsValid(std::string* error) const;
};

class AprilTagDetector : public MarkerDetector {
 public:
  // Throws std::invalid_argument for invalid options.
  explicit AprilTagDetector(const AprilTagDetectorOptions& options = {});
  ~AprilTagDetector() override;
  AprilTagDetector(const AprilTagDetector&) = delete;
  AprilTagDetector& operator=(const AprilTagDetector&) = delete;

  // CV_8UC1 grey or CV_8UC3 BGR. libapriltag's detector is not re-entrant: calls on one
  // instance are serialised internally.
  std::vector<MarkerDetection> Detect(const cv::Mat& image) const override;
  std::string family() const override { return AprilTagFamilyName(options_.family); }
  const AprilTagDetectorOptions& options() const { return options_; }

 private:
  struct Impl;
  AprilTagDetectorOptions options_;
  std::unique_ptr<Impl> impl_;
};

// The tag's printable pattern, one pixel per cell (CV_8UC1, 0 black / 255 white), with
// libapriltag's full `total_width` (including the outer white ring); row 0 is the top.
// Throws std::out_of_range for an id outside the family.
cv::Mat AprilTagCells(AprilTagFamily family, int id);
// `width_at_border` of the family: cells across the detection square.
int AprilTagBorderWidthCells(AprilTagFamily family);

}  // namespace freedog

#endif  // FREEDOG_VISION_APRILTAG_DETECTOR_H_
