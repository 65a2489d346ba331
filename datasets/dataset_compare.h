#ifndef FREEDOG_DATASETS_DATASET_COMPARE_H_
#define FREEDOG_DATASETS_DATASET_COMPARE_H_

#include <cstddef>
#include <string>
#include <vector>

#include "datasets/dataset.h"

namespace freedog {

// Compares two datasets field by field, every double bit for bit (a lossless round trip
// through the files must reproduce each value exactly, not approximately). Returns one
// human-readable line per difference, e.g. "imu[12].accel: 9.8100000000000005 vs 9.81",
// at most `max_differences` of them; empty when the datasets are identical.
//
// Compared: dataset.yaml info, calibration, the marker maps, joint and foot names, every sample of every
// stream, the frame list and the truth. Not compared: frame_images (where the pixels come
// from: a read dataset points at files, a made one holds cv::Mats); compare image files
// with CompareFiles when that matters.
std::vector<std::string> CompareDatasets(const Dataset& a, const Dataset& b, size_t max_differences = 20);

// Byte-for-byte comparison of two files; false (and `why` set) if they differ or either
// cannot be read.
bool FilesIdentical(const std::string& path_a, const std::string& path_b, std::string* why);

}  // namespace freedog

#endif  // FREEDOG_DATASETS_DATASET_COMPARE_H_
