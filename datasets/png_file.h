#ifndef FREEDOG_DATASETS_PNG_FILE_H_
#define FREEDOG_DATASETS_PNG_FILE_H_

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace freedog {

// Writes `image` as a lossless PNG the way every dataset writer does, so that a frame gets
// the same bytes whether it is streamed to disk while a simulation runs or encoded by
// WriteDataset. Huffman-only deflate: camera images carry sensor noise that leaves little for
// string matching, which would cost more time than it saves bytes. 8-bit images with 1, 3
// or 4 channels go through EncodePngHuffman (OpenCV's libpng path with the same strategy took
// ~7.6 ms per 640x480 frame, mostly libpng's per-row filter search and zlib's generic
// bit output); other images through cv::imwrite. Returns false (never throws) when the image
// cannot be encoded or the file cannot be written.
bool WritePngFile(const std::string& path, const cv::Mat& image);

// The PNG file of an 8-bit (CV_8UC1 grey, CV_8UC3 BGR or CV_8UC4 BGRA) image: Paeth-filtered
// rows, one dynamic-Huffman literal-only deflate block per ~32 KB. Deterministic (same
// pixels, same bytes). Returns false for other image types.
bool EncodePngHuffman(const cv::Mat& image, std::vector<uint8_t>* png);

}  // namespace freedog

#endif  // FREEDOG_DATASETS_PNG_FILE_H_
