#ifndef FREEDOG_DATASETS_EXAMPLE_DATASET_H_
#define FREEDOG_DATASETS_EXAMPLE_DATASET_H_

#include <cstdint>
#include <string>
#include <vector>

#include "datasets/dataset.h"

namespace freedog {

// A small synthetic dataset for tests and demos that fills every file of the format:
// joints (q, dq, tau) at 100 Hz, IMU (with orientation) at 100 Hz, feet at 100 Hz, mocap
// at 200 Hz for "body" and a static rig "board" (interleaved rows sharing stamps),
// camera frames at 20 Hz as 64x48 colour images (FrameImage::pixels), calibration with a
// camera, and truth (body state at 200 Hz, contacts at 100 Hz, true calibration).
//
// The signals are sinusoids with phases drawn from `seed`, so the numbers are not round
// and exercise the exact-digits path; the body moves forward at 0.1 m/s while yawing, and
// the IMU/mocap/truth are mutually consistent (derived from the same body trajectory).
// All streams start at t = 1 s and share stamps on the 50 ms grid, which exercises the
// replay tie order. Deterministic for a given seed on every platform.
Dataset MakeExampleDataset(const std::vector<std::string>& joint_names,
                           const std::vector<std::string>& foot_names, double duration_s, uint64_t seed);

// LittleDog joint and foot names in the canonical order (FL, FR, HL, HR; hx, hy, k).
std::vector<std::string> LittleDogJointNames();
std::vector<std::string> LittleDogFootNames();

}  // namespace freedog

#endif  // FREEDOG_DATASETS_EXAMPLE_DATASET_H_
