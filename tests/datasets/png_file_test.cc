#include "datasets/png_file.h"

#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace freedog {
namespace {

// A camera-like frame: a smooth gradient (what the Paeth filter predicts well) plus sensor
// noise (what leaves little for string matching).
cv::Mat CameraLikeFrame() {
  cv::Mat frame(480, 640, CV_8UC3);
  cv::Mat noise(frame.size(), CV_16SC3);
  cv::randn(noise, 0, 2);
  for (int r = 0; r < frame.rows; ++r) {
    for (int c = 0; c < frame.cols; ++c) {
      const cv::Vec3s n = noise.at<cv::Vec3s>(r, c);
      frame.at<cv::Vec3b>(r, c) =
          cv::Vec3b(cv::saturate_cast<uint8_t>(c / 3 + n[0]), cv::saturate_cast<uint8_t>(r / 2 + n[1]),
                    cv::saturate_cast<uint8_t>((r + c) / 5 + n[2]));
    }
  }
  return frame;
}

// OpenCV decodes the encoder's files to the exact pixels, for a camera-like frame and for odd
// sizes, grey and BGRA images, and the bytes are the same every time.
TEST(PngFile, EncodedImagesDecodeToTheirPixels) {
  cv::Mat grey(37, 53, CV_8UC1), bgra(5, 9, CV_8UC4);
  cv::randu(grey, 0, 256);
  cv::randu(bgra, 0, 256);
  const std::vector<cv::Mat> images = {CameraLikeFrame(), grey, bgra,
                                       cv::Mat(3, 2, CV_8UC3, cv::Scalar(7, 7, 7))};
  for (const cv::Mat& image : images) {
    std::vector<uint8_t> png, again;
    ASSERT_TRUE(EncodePngHuffman(image, &png));
    ASSERT_TRUE(EncodePngHuffman(image, &again));
    EXPECT_EQ(png, again);  // deterministic
    const cv::Mat decoded = cv::imdecode(png, cv::IMREAD_UNCHANGED);
    ASSERT_EQ(decoded.type(), image.type());
    ASSERT_EQ(decoded.size(), image.size());
    EXPECT_EQ(cv::norm(decoded, image, cv::NORM_INF), 0.0);
  }
}

// Other types are refused by the Huffman path; WritePngFile still writes them (cv::imwrite)
// and reports an unwritable path instead of throwing.
TEST(PngFile, OtherTypesAndBadPaths) {
  std::vector<uint8_t> png;
  EXPECT_FALSE(EncodePngHuffman(cv::Mat(4, 4, CV_16UC1, cv::Scalar(1000)), &png));
  const std::string path = testing::TempDir() + "/png_file_test_16u.png";
  const cv::Mat deep(4, 4, CV_16UC1, cv::Scalar(1000));
  ASSERT_TRUE(WritePngFile(path, deep));
  EXPECT_EQ(cv::norm(cv::imread(path, cv::IMREAD_UNCHANGED), deep, cv::NORM_INF), 0.0);
  std::remove(path.c_str());
  EXPECT_FALSE(WritePngFile("/nonexistent-dir/x.png", cv::Mat(2, 2, CV_8UC1, cv::Scalar(0))));
}

}  // namespace
}  // namespace freedog
