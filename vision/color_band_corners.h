// Corners of the coloured-band markers (§5.4.1; steps 6 and 7 of color_band_detector.h):
// the initial quadrilateral of a band's blob, its sub-pixel refinement on intensity edges,
// the thesis' minimum-eigenvalue corner search, and the marker-wide refinement of all
// corners through one homography. Used by ColorBandDetector only.
#ifndef FREEDOG_VISION_COLOR_BAND_CORNERS_H_
#define FREEDOG_VISION_COLOR_BAND_CORNERS_H_

#include <array>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "vision/camera_model.h"
#include "vision/color_band_detector.h"

namespace freedog {
namespace color_band {

// Initial quadrilateral from the convex hull of the edge pixels of a blob
// (`pixels`, indices into the image; blob_of_pixel[p] == blob_index on them); false if the hull
// does not reduce to 4 convex corners.
bool InitialQuad(const std::vector<int>& pixels, const std::vector<int>& blob_of_pixel, int blob_index, int w,
                 int h, std::array<Eigen::Vector2d, 4>* quad);

// Edge measurements on one image (step 6), in the fitting plane: normalised coordinates with
// a camera (so that the lens' curvature of straight edges does not bias line fits), pixels
// otherwise. Keeps references to its arguments.
class CornerFitter {
 public:
  CornerFitter(const cv::Mat& image, const ColorBandDetectorOptions& o,
               const std::optional<PinholeRadtand>& camera)
      : image_(image), o_(o), camera_(camera) {}

  // Image point -> fitting plane.
  bool ToPlane(const Eigen::Vector2d& px, Eigen::Vector2d* xy) const;
  Eigen::Vector2d FromPlane(const Eigen::Vector2d& xy) const;

  // Sub-pixel edge samples along the side a -> b of a band whose interior contains
  // `centre`, in fitting-plane coordinates; false if the side is too short.
  // `outer_levels` (optional) receives the intensity just outside the edge at each sample.
  bool SampleSide(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& centre,
                  double search, std::vector<Eigen::Vector2d>* points,
                  std::vector<float>* outer_levels = nullptr, double samples_per_px = 1.0) const;

  // Refines a convex quadrilateral (4 corners, cyclic) in place; false when a side has too
  // few edge samples or the lines do not intersect sensibly.
  bool Refine(std::array<Eigen::Vector2d, 4>* quad, double search) const;

  // Thesis §5.4.1: move each corner to the nearby pixel with the largest minimum eigenvalue
  // of the gradient covariance (cv::cornerMinEigenVal), with a parabolic sub-pixel step.
  void MinEigenRefine(std::array<Eigen::Vector2d, 4>* quad) const;

 private:
  static constexpr double kStep = 0.5;  // profile sample spacing [px]
  const cv::Mat& image_;
  const ColorBandDetectorOptions& o_;
  const std::optional<PinholeRadtand>& camera_;
};

// Marker-wide refinement (step 7): the homography H from the marker plane (x, y of M, in
// units of `scale` metres) to the fitting plane that minimises the distances of all edge
// samples to the images of the band sides they were taken on. Every corner then rests on
// the samples of all sides of the marker instead of the two through it, which matters for
// the short sides of small, distant bands. samples[4 i + j] belong to side j of band i (from
// corner 4 i + j to the next corner of that band).
bool RefineMarkerHomography(const std::vector<Eigen::Vector3d>& corners_marker, double scale,
                            const std::vector<std::vector<Eigen::Vector2d>>& samples, Eigen::Matrix3d* H);

}  // namespace color_band
}  // namespace freedog

#endif  // FREEDOG_VISION_COLOR_BAND_CORNERS_H_
