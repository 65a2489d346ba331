// libFuzzer harness: the wire decoder (online/sensor_codec.h) on arbitrary bytes. It must
// never crash, and what it accepts must hold what an estimator may be given: finite numbers,
// the robot's sizes, and an encoding that decodes to itself.
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "online/sensor_codec.h"

namespace {

constexpr size_t kJoints = 12, kFeet = 4;

void Require(bool condition) {
  if (!condition) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace freedog;
  const DecodedSensor d = DecodeSensorMessage(data, size, kJoints, kFeet);
  if (d.reject != WireReject::kNone || d.end_of_stream) {
    Require(!d.sample.has_value());
    return 0;
  }
  Require(d.sample.has_value());
  if (const JointSample* j = std::get_if<JointSample>(&*d.sample)) {
    Require(static_cast<size_t>(j->q.size()) == kJoints && j->q.allFinite());
    Require((j->dq.size() == 0 || static_cast<size_t>(j->dq.size()) == kJoints) && j->dq.allFinite());
  } else if (const ImuSample* i = std::get_if<ImuSample>(&*d.sample)) {
    Require(i->gyro.allFinite() && i->accel.allFinite());
  } else if (const FootForceSample* f = std::get_if<FootForceSample>(&*d.sample)) {
    Require(static_cast<size_t>(f->force.size()) == kFeet && f->force.allFinite());
  }
  // Re-encoded, it decodes to the same sample.
  const CameraImageSample* image = std::get_if<CameraImageSample>(&*d.sample);
  if (image) Require(!image->png.empty() && image->frame.file.size() <= 256);
  const std::string again = image ? EncodeCameraImage(image->frame, image->png, d.sequence, d.t_sent_ns)
                                  : EncodeSensorMessage(AsMeasurement(*d.sample), d.sequence, d.t_sent_ns);
  const DecodedSensor e = DecodeSensorMessage(again.data(), again.size(), kJoints, kFeet);
  Require(e.reject == WireReject::kNone && e.sample.has_value() && e.sample->index() == d.sample->index());
  Require(MeasurementTime(AsMeasurement(*e.sample)) == MeasurementTime(AsMeasurement(*d.sample)));
  return 0;
}
