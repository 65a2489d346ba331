#include "vision/chessboard_detector.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace freedog {

bool ChessboardGeometry::IsValid(std::string* error) const {
  // OpenCV needs at least 3 corners per side to order the grid unambiguously.
  if (cols < 3 || rows < 3) {
    if (error)
      *error = "chessboard needs at least 3x3 inner corners (got " + std::to_string(cols) + "x" +
               std::to_string(rows) + ")";
    return false;
  }
  if (!(square_size > 0.0) || !std::isfinite(square_size)) {
    if (error) *error = "chessboard square size must be positive";
    return false;
  }
  return true;
}

std::vector<cv::Point3f> ChessboardGeometry::ObjectPoints() const {
  std::vector<cv::Point3f> points;
  points.reserve(NumCorners());
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      points.emplace_back(static_cast<float>(c * square_size), static_cast<float>(r * square_size), 0.0f);
    }
  }
  return points;
}

bool ChessboardDetectorOptions::IsValid(std::string* error) const {
  if (subpix_half_window < 1) {
    if (error) *error = "ChessboardDetectorOptions.subpix_half_window must be at least 1";
    return false;
  }
  if (subpix_max_iterations < 1 || !(subpix_epsilon > 0.0)) {
    if (error)
      *error = "ChessboardDetectorOptions: subpix_max_iterations and subpix_epsilon must be positive";
    return false;
  }
  return true;
}

namespace {

// Smallest distance between grid neighbours [px]: the scale of the board in this view.
double MinNeighbourDistance(const std::vector<cv::Point2f>& corners, int cols, int rows) {
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const cv::Point2f& p = corners[r * cols + c];
      if (c + 1 < cols) best = std::min(best, cv::norm(p - corners[r * cols + c + 1]));
      if (r + 1 < rows) best = std::min(best, cv::norm(p - corners[(r + 1) * cols + c]));
    }
  }
  return best;
}

}  // namespace

bool DetectChessboard(const cv::Mat& image, const ChessboardGeometry& board,
                      const ChessboardDetectorOptions& options, std::vector<cv::Point2f>* corners) {
  std::string error;
  if (!board.IsValid(&error) || !options.IsValid(&error)) throw std::invalid_argument(error);
  if (image.empty()) throw std::invalid_argument("DetectChessboard: empty image");
  cv::Mat gray;
  if (image.channels() == 3) {
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  } else if (image.channels() == 1) {
    gray = image;
  } else {
    throw std::invalid_argument("DetectChessboard: expected a grey or BGR image");
  }
  if (gray.depth() != CV_8U) throw std::invalid_argument("DetectChessboard: expected an 8-bit image");

  int flags = 0;
  if (options.adaptive_threshold) flags |= cv::CALIB_CB_ADAPTIVE_THRESH;
  if (options.normalize_image) flags |= cv::CALIB_CB_NORMALIZE_IMAGE;
  if (options.fast_check) flags |= cv::CALIB_CB_FAST_CHECK;
  std::vector<cv::Point2f> found;
  if (!cv::findChessboardCorners(gray, board.PatternSize(), found, flags)) return false;
  if (static_cast<int>(found.size()) != board.NumCorners()) return false;

  // The window must stay inside the corner's own four squares: half a square at most,
  // minus a pixel for the blur of the edges.
  const double spacing = MinNeighbourDistance(found, board.cols, board.rows);
  const int half = std::max(1, std::min(options.subpix_half_window, static_cast<int>(spacing * 0.5) - 1));
  cv::cornerSubPix(gray, found, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT,
                                    options.subpix_max_iterations, options.subpix_epsilon));
  *corners = std::move(found);
  return true;
}

}  // namespace freedog
