#ifndef FREEDOG_DATASETS_SIM_CAMERA_FRAME_SCHEDULE_H_
#define FREEDOG_DATASETS_SIM_CAMERA_FRAME_SCHEDULE_H_

#include <cstdint>
#include <vector>

#include "datasets/sim/sim_camera_options.h"

namespace freedog {

// When each camera frame is exposed, what stamp it carries and when the host receives it
// (§5.2.3). Fresh frames are exposed on the grid k / rate_hz and stamped t_exposure - td + jitter;
// a re-delivered frame (the driver fault) repeats an earlier frame, stamp and image, at a
// later arrival time; a late frame (late_rate_hz) arrives after frames exposed later. Rows are
// in arrival order and arrival times strictly increase.
struct CameraFrameTiming {
  int source = 0;             // index of the fresh frame whose image this row carries
  int64_t t_exposure_ns = 0;  // true exposure time (the image shows the scene then)
  int64_t t_stamp_ns = 0;     // the camera stamp, t_ns in cam0/frames.csv
  int64_t t_arrival_ns = 0;   // host reception, t_arrival_ns in cam0/frames.csv
  bool redelivered = false;   // a stale duplicate of frame `source`
};

// The frames of a run of duration_s seconds (exposures on the grid k / rate_hz in
// [0, duration_s], from the first whose stamp is >= 0), deterministic per seed.
std::vector<CameraFrameTiming> ScheduleCameraFrames(const SimCameraOptions& options, double duration_s,
                                                    uint64_t seed);

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_CAMERA_FRAME_SCHEDULE_H_
