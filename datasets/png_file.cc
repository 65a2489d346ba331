#include "datasets/png_file.h"

#include <vector>

#include <opencv2/imgcodecs.hpp>

namespace freedog {

bool WritePngFile(const std::string& path, const cv::Mat& image) {
  static const std::vector<int> kParams = {cv::IMWRITE_PNG_STRATEGY,
                                           cv::IMWRITE_PNG_STRATEGY_HUFFMAN_ONLY};
  try {
    return cv::imwrite(path, image, kParams);
  } catch (const cv::Exception&) {
    return false;
  }
}

}  // namespace freedog
