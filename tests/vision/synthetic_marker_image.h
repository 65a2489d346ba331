// Synthetic frames for vision tests and benchmarks that must not depend on the renderer:
// a planar pattern drawn through a plane-to-image homography on a textured background,
// supersampled 4x and area-averaged so that edges carry partial-coverage grey levels.
#ifndef FREEDOG_TESTS_VISION_SYNTHETIC_MARKER_IMAGE_H_
#define FREEDOG_TESTS_VISION_SYNTHETIC_MARKER_IMAGE_H_

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "vision/color_band_marker.h"

namespace freedog {
namespace testing_util {

constexpr int kSupersample = 4;

// Homography from the marker plane (x, y of M [m]) to pixels for a pinhole camera K at T_c_m.
inline Eigen::Matrix3d PlaneHomography(const Eigen::Matrix3d& K, const Eigen::Matrix3d& R_c_m,
                                       const Eigen::Vector3d& t_c_m) {
  Eigen::Matrix3d M;
  M << R_c_m.col(0), R_c_m.col(1), t_c_m;
  return K * M;
}

inline cv::Point2f Apply(const Eigen::Matrix3d& H, double x, double y) {
  const Eigen::Vector3d p = H * Eigen::Vector3d(x, y, 1.0);
  return cv::Point2f(static_cast<float>(p.x() / p.z()), static_cast<float>(p.y() / p.z()));
}

// Smooth random texture (values around 110-170 per channel), 4x supersampled canvas.
inline cv::Mat Background(cv::Size size, uint64_t seed) {
  cv::RNG rng(seed ? seed : 1);
  cv::Mat small(size.height / 16 + 2, size.width / 16 + 2, CV_8UC3);
  rng.fill(small, cv::RNG::UNIFORM, cv::Scalar(100, 105, 110), cv::Scalar(160, 165, 175));
  cv::Mat canvas;
  cv::resize(small, canvas, cv::Size(size.width * kSupersample, size.height * kSupersample), 0, 0,
             cv::INTER_CUBIC);
  return canvas;
}

// Fills the quad (marker-plane points) on the supersampled canvas.
inline void FillQuad(cv::Mat* canvas, const Eigen::Matrix3d& H, const std::vector<Eigen::Vector2d>& quad,
                     const cv::Scalar& color) {
  constexpr int kShift = 8;
  std::vector<cv::Point> points;
  for (const Eigen::Vector2d& q : quad) {
    const cv::Point2f p = Apply(H, q.x(), q.y());
    // Canvas pixel centre k sits at image coordinate (k + 0.5) / 4 - 0.5.
    const double u = kSupersample * (p.x + 0.5) - 0.5, v = kSupersample * (p.y + 0.5) - 0.5;
    points.emplace_back(static_cast<int>(std::lround(u * (1 << kShift))),
                        static_cast<int>(std::lround(v * (1 << kShift))));
  }
  cv::fillConvexPoly(*canvas, points, color, cv::LINE_8, kShift);
}

inline cv::Mat Downsample(const cv::Mat& canvas) {
  cv::Mat out;
  cv::resize(canvas, out, cv::Size(canvas.cols / kSupersample, canvas.rows / kSupersample), 0, 0,
             cv::INTER_AREA);
  return out;
}

inline std::vector<Eigen::Vector2d> Rect(double x0, double y0, double x1, double y1) {
  return {Eigen::Vector2d(x0, y1), Eigen::Vector2d(x1, y1), Eigen::Vector2d(x1, y0), Eigen::Vector2d(x0, y0)};
}

inline cv::Scalar BandBgr(BandColor c) {
  switch (c) {
    case BandColor::kRed:
      return cv::Scalar(40, 40, 200);
    case BandColor::kGreen:
      return cv::Scalar(60, 170, 50);
    case BandColor::kBlue:
      return cv::Scalar(200, 70, 30);
  }
  return cv::Scalar::all(0);
}

// Draws band markers (each with its plate-to-image homography) on a background.
inline cv::Mat DrawBandMarkers(const std::vector<ColorBandMarker>& markers,
                               const std::vector<Eigen::Matrix3d>& H, cv::Size size, uint64_t seed) {
  cv::Mat canvas = Background(size, seed);
  for (size_t i = 0; i < markers.size(); ++i) {
    const ColorBandMarker& m = markers[i];
    double h = 0.0;
    for (const ColorBand& b : m.bands) h = std::max(h, b.height);
    const double margin = 0.01, half = 0.5 * m.Length() + margin;
    FillQuad(&canvas, H[i], Rect(-half, -0.5 * h - margin, half, 0.5 * h + margin),
             cv::Scalar(235, 235, 235));
    for (int b = 0; b < static_cast<int>(m.bands.size()); ++b) {
      const double cx = m.BandCenterX(b), hw = 0.5 * m.bands[b].width, hh = 0.5 * m.bands[b].height;
      FillQuad(&canvas, H[i], Rect(cx - hw, -hh, cx + hw, hh), BandBgr(m.bands[b].color));
    }
  }
  return Downsample(canvas);
}

// Draws a cell pattern (CV_8UC1, 0 black / 255 white, row 0 on top) of `cell` [m] cells,
// centred on the marker origin, with `margin` [m] of white around it.
inline cv::Mat DrawCells(const cv::Mat& cells, double cell, double margin, const Eigen::Matrix3d& H,
                         cv::Size size, uint64_t seed) {
  cv::Mat canvas = Background(size, seed);
  const double hw = 0.5 * cells.cols * cell, hh = 0.5 * cells.rows * cell;
  FillQuad(&canvas, H, Rect(-hw - margin, -hh - margin, hw + margin, hh + margin), cv::Scalar(235, 235, 235));
  for (int r = 0; r < cells.rows; ++r) {
    for (int c = 0; c < cells.cols; ++c) {
      if (cells.at<uint8_t>(r, c) > 127) continue;
      FillQuad(&canvas, H, Rect(-hw + c * cell, hh - (r + 1) * cell, -hw + (c + 1) * cell, hh - r * cell),
               cv::Scalar(25, 25, 25));
    }
  }
  return Downsample(canvas);
}

}  // namespace testing_util
}  // namespace freedog

#endif  // FREEDOG_TESTS_VISION_SYNTHETIC_MARKER_IMAGE_H_
