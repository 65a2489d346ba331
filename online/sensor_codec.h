// Sensor messages on the wire (online/proto/freedog.proto, version 1) to and from the
// dataset's samples (datasets/measurements.h), with every check a receiver needs before a
// sample may reach an estimator: the bytes parse, the version is known, there is a payload,
// every number is finite, and the vectors have the robot's sizes. A message that fails is
// rejected with a reason (counted by the receiver), never thrown and never half-used.
#ifndef FREEDOG_ONLINE_SENSOR_CODEC_H_
#define FREEDOG_ONLINE_SENSOR_CODEC_H_

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>

#include "datasets/measurements.h"

namespace freedog {

inline constexpr uint32_t kWireSchemaVersion = 1;

// A camera frame with its image as it came over the wire (the frame's PNG bytes).
struct CameraImageSample {
  CameraFrame frame;
  std::string png;
};

// A sample owned by the receiver (a Measurement points into one: AsMeasurement).
using OwnedMeasurement =
    std::variant<ImuSample, JointSample, FootForceSample, MocapSample, CameraImageSample>;
Measurement AsMeasurement(const OwnedMeasurement& sample);
// "imu", "joints", "feet", "mocap", "camera": the stream names of counters and notes.
const char* StreamName(const OwnedMeasurement& sample);

enum class WireReject {
  kNone,
  kMalformed,       // not a SensorMessage (truncated, garbage)
  kUnknownVersion,  // header.schema_version is not one this build reads
  kNoPayload,       // a message with nothing in it
  kNonFinite,       // a NaN or infinite field
  kWrongSize,       // a joint or foot vector of another length than the robot's, an empty image
};
// "malformed", "unknown_version", "no_payload", "non_finite", "wrong_size".
const char* WireRejectName(WireReject reject);

struct DecodedSensor {
  WireReject reject = WireReject::kNone;
  std::string detail;  // why, for a note (empty when accepted)
  uint64_t sequence = 0;
  int64_t t_sent_ns = 0;
  bool end_of_stream = false;
  std::optional<OwnedMeasurement> sample;  // set when accepted and not the end of stream
};

// Decodes one SensorMessage. num_joints and num_feet are the robot's (0 feet: any length).
DecodedSensor DecodeSensorMessage(const void* data, size_t size, size_t num_joints, size_t num_feet);

// One measurement as a SensorMessage. A camera frame needs its image: throws
// std::invalid_argument for one (EncodeCameraImage).
std::string EncodeSensorMessage(const Measurement& measurement, uint64_t sequence, int64_t t_sent_ns);
// A camera frame and its PNG bytes as a SensorMessage.
std::string EncodeCameraImage(const CameraFrame& frame, const std::string& png, uint64_t sequence,
                              int64_t t_sent_ns);
std::string EncodeEndOfStream(uint64_t sequence, int64_t t_sent_ns);

// The host's monotonic clock [ns] (CLOCK_MONOTONIC: shared by every process of the host).
int64_t MonotonicNowNs();

}  // namespace freedog

#endif  // FREEDOG_ONLINE_SENSOR_CODEC_H_
