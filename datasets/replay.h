#ifndef FREEDOG_DATASETS_REPLAY_H_
#define FREEDOG_DATASETS_REPLAY_H_

#include <array>
#include <cstddef>
#include <cstdint>

#include "datasets/dataset.h"

namespace freedog {

// Iterates over every measurement of a dataset exactly once, merged in the order of
// ReplayTime (what an online estimator sees: a camera frame when it arrives, and a
// re-delivered old frame again, with its old stamp, when the driver hands it over):
//
//   DatasetReplay replay(dataset);
//   Measurement m;
//   while (replay.Next(&m)) std::visit(handler, m);
//
// Samples with equal time stamps come out in the fixed order imu, joints, feet, mocap,
// camera: an estimator that propagates on the IMU sees the inertial sample before the
// measurements that update at the same instant. Within one stream the file order is kept
// (mocap rows of several objects at one stamp come out as in mocap.csv). Truth is not
// replayed: estimators must not see it.
class DatasetReplay {
 public:
  explicit DatasetReplay(const Dataset& dataset);
  // The replay points into the dataset: a temporary would dangle.
  explicit DatasetReplay(const Dataset&& dataset) = delete;

  // Writes the next measurement to `out`; false when all have been returned.
  bool Next(Measurement* out);
  // Starts over from the first measurement.
  void Reset();
  // Total number of measurements and how many Next() has returned so far.
  size_t size() const;
  size_t position() const { return position_; }

 private:
  static constexpr size_t kStreams = 5;  // imu, joints, feet, mocap, camera
  int64_t StreamTime(size_t stream) const;
  size_t StreamSize(size_t stream) const;

  const Dataset& dataset_;
  std::array<size_t, kStreams> next_{};
  size_t position_ = 0;
};

}  // namespace freedog

#endif  // FREEDOG_DATASETS_REPLAY_H_
