// Förstner's corner covariance on synthetic corners: it must predict the scatter of the
// operator's own corner under image noise, grow along an edge without a corner, scale with
// the noise, and see a colour boundary the grey image does not.
#include "vision/corner_covariance.h"

#include <cmath>
#include <iostream>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/LU>
#include <opencv2/core.hpp>

namespace freedog {
namespace {

// A w x w image, `inside` where x > cx and (if corner) y > cy, `outside` elsewhere, each pixel
// the area average of 8 x 8 samples (the anti-aliasing of a lens and a finite pixel), plus
// Gaussian noise of `noise` grey levels.
cv::Mat Corner(double cx, double cy, bool corner, cv::Vec3b inside, cv::Vec3b outside, double noise,
               std::mt19937* rng, int w = 41) {
  cv::Mat image(w, w, CV_8UC3);
  std::normal_distribution<double> n(0.0, noise);
  for (int v = 0; v < w; ++v) {
    for (int u = 0; u < w; ++u) {
      double frac = 0.0;
      for (int j = 0; j < 8; ++j) {
        for (int i = 0; i < 8; ++i) {
          const double x = u - 0.5 + (i + 0.5) / 8.0, y = v - 0.5 + (j + 0.5) / 8.0;
          frac += (x > cx && (!corner || y > cy)) ? 1.0 / 64.0 : 0.0;
        }
      }
      for (int ch = 0; ch < 3; ++ch) {
        const double value = frac * inside[ch] + (1.0 - frac) * outside[ch] + (noise > 0.0 ? n(*rng) : 0.0);
        image.at<cv::Vec3b>(v, u)[ch] = cv::saturate_cast<uint8_t>(value);
      }
    }
  }
  return image;
}

const cv::Vec3b kBright(200, 200, 200), kDark(50, 50, 50);

TEST(CornerCovariance, PredictsTheScatterOfTheCornerUnderNoise) {
  // 400 noise draws (sigma 4 grey levels on a 150-level step) of a corner at (20.3, 20.6):
  // the operator's corners scatter about their mean with the covariance it reports. The NEES
  // of a 2-D estimate averages 2, and over 400 draws its mean has a sigma of 0.1; the model
  // treats neighbouring gradients as independent, though central differences share pixels
  // (measured 2.15, predicted sigma 0.0225 px against a scatter of 0.0224 px).
  std::mt19937 rng(11);
  const Eigen::Vector2d truth(20.3, 20.6);
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  std::vector<ForstnerCorner> found;
  for (int k = 0; k < 400; ++k) {
    const cv::Mat image = Corner(truth.x(), truth.y(), true, kBright, kDark, 4.0, &rng);
    const ForstnerCorner c = LocateForstnerCorner(image, Eigen::Vector2d(20.0, 21.0));
    ASSERT_TRUE(c.informative);
    found.push_back(c);
    mean += c.corner / 400.0;
  }
  // The 7x7 operator on an anti-aliased corner is biased by less than a tenth of a pixel (it
  // is the covariance that detectors take from it, not the corner).
  EXPECT_LT((mean - truth).norm(), 0.1);
  double nees = 0.0, predicted_sigma = 0.0, scatter2 = 0.0;
  for (const ForstnerCorner& c : found) {
    const Eigen::Vector2d e = c.corner - mean;
    nees += e.dot(c.covariance.inverse() * e) / found.size();
    predicted_sigma += std::sqrt(c.covariance.trace() / 2.0) / found.size();
    scatter2 += e.squaredNorm() / (2.0 * found.size());
  }
  std::cout << "NEES " << nees << ", predicted sigma " << predicted_sigma << " px, scatter "
            << std::sqrt(scatter2) << " px\n";
  EXPECT_GT(nees, 1.6);
  EXPECT_LT(nees, 2.8);
}

TEST(CornerCovariance, GrowsWithTheNoise) {
  // The covariance follows the image: four times the noise (estimated in each window), four
  // times the sigma, within the estimate's scatter over 50 windows.
  std::mt19937 rng(3);
  double sigma_low = 0.0, sigma_high = 0.0;
  for (int k = 0; k < 50; ++k) {
    sigma_low += std::sqrt(
        CornerCovariance(Corner(20.3, 20.6, true, kBright, kDark, 2.0, &rng), Eigen::Vector2d(20, 21))
            .trace());
    sigma_high += std::sqrt(
        CornerCovariance(Corner(20.3, 20.6, true, kBright, kDark, 8.0, &rng), Eigen::Vector2d(20, 21))
            .trace());
  }
  EXPECT_GT(sigma_high / sigma_low, 3.0);
  EXPECT_LT(sigma_high / sigma_low, 5.0);
}

TEST(CornerCovariance, AnEdgeWithoutACornerIsUncertainAlongIt) {
  // A vertical edge locates x, not y (the aperture problem): the covariance along y is at
  // least 100 times that across, and x stays well located.
  std::mt19937 rng(5);
  const ForstnerCorner edge =
      LocateForstnerCorner(Corner(20.3, 0.0, false, kBright, kDark, 2.0, &rng), Eigen::Vector2d(20, 20));
  EXPECT_FALSE(edge.informative);  // an edge, no corner
  const Eigen::Matrix2d& C = edge.covariance;
  EXPECT_GT(C(1, 1), 100.0 * C(0, 0));
  EXPECT_LT(std::sqrt(C(0, 0)), 0.2);
}

TEST(CornerCovariance, SeesAColourBoundaryTheGreyImageDoesNot) {
  // Red against green of the same brightness (0.299 * 200 = 0.587 * 102): the grey image has
  // no corner there, every colour channel does.
  std::mt19937 rng(7);
  const cv::Mat colour = Corner(20.3, 20.6, true, cv::Vec3b(0, 0, 200), cv::Vec3b(0, 102, 0), 1.0, &rng);
  cv::Mat grey(colour.size(), CV_8UC1);
  for (int v = 0; v < colour.rows; ++v) {
    for (int u = 0; u < colour.cols; ++u) {
      const cv::Vec3b p = colour.at<cv::Vec3b>(v, u);
      grey.at<uint8_t>(v, u) = cv::saturate_cast<uint8_t>(0.114 * p[0] + 0.587 * p[1] + 0.299 * p[2]);
    }
  }
  const double s_colour = std::sqrt(CornerCovariance(colour, Eigen::Vector2d(20, 21)).trace());
  const double s_grey = std::sqrt(CornerCovariance(grey, Eigen::Vector2d(20, 21)).trace());
  EXPECT_LT(s_colour, 0.1);
  EXPECT_GT(s_grey, 10.0 * s_colour);
}

TEST(CornerCovariance, NoInformationOutsideTheImageAndBadInputRefused) {
  std::mt19937 rng(1);
  const cv::Mat image = Corner(20.3, 20.6, true, kBright, kDark, 1.0, &rng);
  const ForstnerCorner edge =
      LocateForstnerCorner(image, Eigen::Vector2d(2.0, 20.0));  // window off the image
  EXPECT_FALSE(edge.informative);
  EXPECT_DOUBLE_EQ(edge.covariance(0, 0), 100.0 * 100.0);
  const cv::Mat flat(41, 41, CV_8UC1, cv::Scalar(90));
  EXPECT_FALSE(LocateForstnerCorner(flat, Eigen::Vector2d(20, 20)).informative);
  EXPECT_FALSE(LocateForstnerCorner(image, Eigen::Vector2d(std::nan(""), 20)).informative);
  EXPECT_THROW(CornerCovariance(cv::Mat(41, 41, CV_32FC1), Eigen::Vector2d(20, 20)), std::invalid_argument);
  CornerCovarianceOptions bad;
  bad.half_window_px = 0;
  EXPECT_THROW(CornerCovariance(image, Eigen::Vector2d(20, 20), bad), std::invalid_argument);
}

}  // namespace
}  // namespace freedog
