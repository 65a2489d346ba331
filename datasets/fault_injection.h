// Fault injection: corrupts the sensor streams of an in-memory Dataset the way real robots
// fail (a silent IMU, a driver delivering a message twice or out of order, missed encoder
// counts, a NaN from a flaky bus), so that estimators can be tested against it. Truth is never
// touched: the estimate is still scored against what really happened.
#ifndef FREEDOG_DATASETS_FAULT_INJECTION_H_
#define FREEDOG_DATASETS_FAULT_INJECTION_H_

#include <cstddef>
#include <string>

#include "datasets/dataset.h"

namespace freedog {

// Every fault is off by default. Times are in seconds relative to the first joint sample
// (dataset.joints.front().t_ns; the first IMU sample when there are no joints). Sample
// counts n are 1-based positions in the stream: "every n-th" means positions n, 2n, 3n, ...
struct FaultInjectionOptions {
  // IMU dropout: remove every imu sample with t in [imu_dropout_start_s,
  // imu_dropout_start_s + imu_dropout_duration_s). Duration 0 = off.
  double imu_dropout_start_s = 0.0;
  double imu_dropout_duration_s = 0.0;
  // Duplicate messages: every n-th imu and every n-th joint sample is repeated right after
  // itself (same stamp and values). 0 = off.
  int duplicate_every_n = 0;
  // Out of order: the n-th sample and its successor, the 2n-th and its successor, ... are
  // swapped, in the imu and in the joint stream (n >= 2 so that pairs never overlap). 0 = off.
  int swap_every_n = 0;
  // Encoder jump: from encoder_jump_time_s on, joint `encoder_jump_joint` (index into
  // Dataset::joint_names) reads encoder_jump_rad more (missed counts that persist; only q
  // changes, dq and tau are left alone). encoder_jump_rad 0 = off.
  double encoder_jump_time_s = 0.0;
  int encoder_jump_joint = 0;
  double encoder_jump_rad = 0.0;
  // NaN samples: every n-th imu sample gets a NaN gyro. 0 = off.
  int nan_every_n = 0;

  // False (with a reason in *error when non-null) for negative or non-finite times, a
  // negative duration, negative counts, swap_every_n == 1, a negative joint index or a
  // non-finite jump.
  bool IsValid(std::string* error) const;
};

// What InjectFaults did.
struct FaultInjectionReport {
  size_t imu_removed = 0;     // by the dropout
  size_t duplicated = 0;      // extra samples inserted, imu and joints together
  size_t swapped = 0;         // pairs swapped, imu and joints together
  size_t nan_samples = 0;     // imu samples given a NaN gyro
  bool encoder_jump = false;  // some joint sample was offset
  // One line, e.g. "removed 200 imu samples, 58 duplicates, 41 swapped pairs, ...".
  std::string Describe() const;
};

// Applies the faults to the imu and joint streams of `dataset` in place, in this order:
// dropout, NaN samples, encoder jump (on the original stream positions), then swaps, then
// duplicates. Truth (and every other stream) is untouched. Throws std::invalid_argument for
// invalid options, a null dataset, or an encoder-jump joint index outside joint_names.
FaultInjectionReport InjectFaults(const FaultInjectionOptions& options, Dataset* dataset);

}  // namespace freedog

#endif  // FREEDOG_DATASETS_FAULT_INJECTION_H_
