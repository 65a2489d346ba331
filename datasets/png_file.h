#pragma once

#include <string>

#include <opencv2/core.hpp>

namespace freedog {

// Writes `image` as a lossless PNG the way every dataset writer does, so that a frame gets
// the same bytes whether it is streamed to disk while a simulation runs or encoded by
// WriteDataset. Huffman-only deflate: camera images carry sensor noise that leaves little for
// string matching, which would cost more time than it saves bytes (about 7 ms against 10 ms per
// 640x480 frame in OpenCV 4.6, similar size). Returns false (never throws) when OpenCV cannot
// encode or write the file.
bool WritePngFile(const std::string& path, const cv::Mat& image);

}  // namespace freedog
