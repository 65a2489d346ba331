// Chessboard corner detection for calibration (§5.2.2: "the corners of the chessboard
// represent a set of correspondences between image points and world points"): OpenCV's
// cv::findChessboardCorners followed by cv::cornerSubPix refinement.
#ifndef FREEDOG_VISION_CHESSBOARD_DETECTOR_H_
#define FREEDOG_VISION_CHESSBOARD_DETECTOR_H_

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace freedog {

// A planar chessboard target. Corners are counted as OpenCV counts them: inner corners
// (where four squares meet), so a board of 10 x 7 squares has 9 x 6 inner corners.
// The board frame has its origin at the first inner corner, x along a row (`cols`
// corners), y along a column (`rows` corners), z = 0 on the board (OpenCV's object points).
struct ChessboardGeometry {
  int cols = 9;                // inner corners per row (OpenCV patternSize.width)
  int rows = 6;                // inner corners per column (patternSize.height)
  double square_size = 0.025;  // edge of one square [m]

  bool IsValid(std::string* error) const;
  cv::Size PatternSize() const { return cv::Size(cols, rows); }
  int NumCorners() const { return cols * rows; }
  // The inner corners in the board frame, row by row (the order of cv::findChessboardCorners).
  std::vector<cv::Point3f> ObjectPoints() const;
};

struct ChessboardDetectorOptions {
  // cv::findChessboardCorners flags: adaptive threshold and image normalisation make the
  // detector robust to uneven lighting; the fast check rejects images without a board
  // quickly (important when a calibration set holds many board-less frames).
  bool adaptive_threshold = true;
  bool normalize_image = true;
  bool fast_check = true;
  // Half size of the cv::cornerSubPix search window [px] (window = 2 h + 1). 5 suits
  // squares of ≥ 15 px; the detector shrinks it for smaller squares so that the window
  // never reaches the neighbouring corners (which would bias the estimate).
  int subpix_half_window = 5;
  // cornerSubPix stopping criteria. OpenCV's calibration sample stops at 30 iterations or
  // 0.001 px; a tighter threshold costs little and removes a visible part of the error
  // budget on sharp images.
  int subpix_max_iterations = 50;
  double subpix_epsilon = 1e-4;  // [px]

  bool IsValid(std::string* error) const;
};

// Detects the board in an 8-bit grey or BGR image. Returns true and the refined corners
// (row by row, NumCorners() of them) when the complete board is found, false otherwise.
// Throws std::invalid_argument for an empty image or an invalid geometry / options.
bool DetectChessboard(const cv::Mat& image, const ChessboardGeometry& board,
                      const ChessboardDetectorOptions& options, std::vector<cv::Point2f>* corners);

}  // namespace freedog

#endif  // FREEDOG_VISION_CHESSBOARD_DETECTOR_H_
