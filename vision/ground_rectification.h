// Ground-plane rectification (§5.3.1): with the camera pose T_w_c known and the terrain
// planar, every image point's ray meets the ground once; the image corners' rays outline the
// visible ground patch, and projecting each cell of a metric grid on the ground back into the
// image gives the virtual overhead view ("a new image representing an orthographic
// projection of the ground"). Cells whose point has no projection in the image (behind the
// camera, outside the frame, beyond the distortion model's fold, or farther than max_range)
// are marked invalid, as the thesis disregards them.
//
// Overhead grid: the horizontal plane z = ground_height of W, cells of `resolution` metres;
// cell (row r, column c) is centred at x = min_xy.x + (c + 0.5) res, y = max_xy.y - (r + 0.5)
// res, so the overhead image shows W's x to the right and y up, like a map.
#ifndef FREEDOG_VISION_GROUND_RECTIFICATION_H_
#define FREEDOG_VISION_GROUND_RECTIFICATION_H_

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "kinematics/rigid_transform.h"
#include "vision/camera_model.h"

namespace freedog {

struct GroundRectificationOptions {
  double ground_height = 0.0;                            // z of the ground plane in W [m]
  double resolution = 0.01;                              // cell size [m] (the thesis' maps: about 1 cm)
  Eigen::Vector2d min_xy = Eigen::Vector2d(-1.0, -1.0);  // overhead window in W [m]
  Eigen::Vector2d max_xy = Eigen::Vector2d(1.0, 1.0);
  // Ground farther than this from the camera is left out: near the horizon a cell spans
  // many metres of rays and a pixel many cells.
  double max_range = 3.0;  // [m]

  bool IsValid(std::string* error) const;
  int cols() const;
  int rows() const;
  // Centre of cell (row, col) in W's x-y.
  Eigen::Vector2d CellCenter(int row, int col) const;
};

struct OverheadImage {
  cv::Mat bgr;    // CV_8UC3 rows() x cols(); invalid cells are black
  cv::Mat valid;  // CV_8UC1, 255 where the cell was seen
  cv::Mat range;  // CV_32FC1, distance camera -> cell centre [m] (0 where invalid)
};

// The ground outline seen by the camera: where the rays of points along the image border
// (`samples_per_side` per side, so that distortion's curved border is followed) meet the
// ground within max_range, in W's x-y, in border order. Rays that miss the ground (above the
// horizon) are clipped at max_range along their horizontal direction. Empty when the camera
// is below the ground.
std::vector<Eigen::Vector2d> VisibleGroundPolygon(const PinholeRadtand& camera, cv::Size image_size,
                                                  const Rigid3d& T_w_c,
                                                  const GroundRectificationOptions& options,
                                                  int samples_per_side = 8);

// The virtual overhead view of `image` (CV_8UC3) taken at T_w_c. Throws std::invalid_argument
// for an empty or non-BGR image and invalid options.
OverheadImage RectifyGround(const cv::Mat& image, const PinholeRadtand& camera, const Rigid3d& T_w_c,
                            const GroundRectificationOptions& options);

}  // namespace freedog

#endif  // FREEDOG_VISION_GROUND_RECTIFICATION_H_
