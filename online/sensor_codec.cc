#include "online/sensor_codec.h"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <type_traits>

#include "freedog.pb.h"
#include "online/wire_eigen.h"

namespace freedog {
namespace {

bool Finite(const wire::Vector3& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}
bool Finite(const wire::Quaternion& q) {
  return std::isfinite(q.w()) && std::isfinite(q.x()) && std::isfinite(q.y()) && std::isfinite(q.z());
}
template <typename Repeated>
bool AllFinite(const Repeated& values) {
  for (double v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}
template <typename Repeated>
Eigen::VectorXd ToVector(const Repeated& values) {
  Eigen::VectorXd out(values.size());
  for (int i = 0; i < values.size(); ++i) out[i] = values[i];
  return out;
}
void FromVector(const Eigen::VectorXd& v, google::protobuf::RepeatedField<double>* out) {
  out->Reserve(static_cast<int>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) out->Add(v[i]);
}

DecodedSensor Reject(DecodedSensor d, WireReject reason, std::string detail) {
  d.reject = reason;
  d.detail = std::move(detail);
  d.sample.reset();
  return d;
}

}  // namespace

Measurement AsMeasurement(const OwnedMeasurement& sample) {
  return std::visit(
      [](const auto& s) -> Measurement {
        if constexpr (std::is_same_v<std::decay_t<decltype(s)>, CameraImageSample>) {
          return &s.frame;
        } else {
          return &s;
        }
      },
      sample);
}

const char* StreamName(const OwnedMeasurement& sample) {
  static const char* const kNames[] = {"imu", "joints", "feet", "mocap", "camera"};
  return kNames[sample.index()];
}

const char* WireRejectName(WireReject reject) {
  switch (reject) {
    case WireReject::kNone:
      return "none";
    case WireReject::kMalformed:
      return "malformed";
    case WireReject::kUnknownVersion:
      return "unknown_version";
    case WireReject::kNoPayload:
      return "no_payload";
    case WireReject::kNonFinite:
      return "non_finite";
    case WireReject::kWrongSize:
      return "wrong_size";
  }
  return "unknown";
}

DecodedSensor DecodeSensorMessage(const void* data, size_t size, size_t num_joints, size_t num_feet) {
  DecodedSensor d;
  wire::SensorMessage message;
  if (size > static_cast<size_t>(INT32_MAX) || !message.ParseFromArray(data, static_cast<int>(size)))
    return Reject(d, WireReject::kMalformed, "not a SensorMessage (" + std::to_string(size) + " bytes)");
  d.sequence = message.header().sequence();
  d.t_sent_ns = message.header().t_sent_ns();
  if (message.header().schema_version() != kWireSchemaVersion)
    return Reject(d, WireReject::kUnknownVersion,
                  "schema version " + std::to_string(message.header().schema_version()) +
                      ", this build reads " + std::to_string(kWireSchemaVersion));
  switch (message.payload_case()) {
    case wire::SensorMessage::kImu: {
      const wire::Imu& m = message.imu();
      if (!Finite(m.gyro()) || !Finite(m.accel()) || (m.has_orientation() && !Finite(m.orientation())))
        return Reject(d, WireReject::kNonFinite, "imu sample with a non-finite field");
      ImuSample s;
      s.t_ns = m.t_ns();
      s.gyro = ToEigen(m.gyro());
      s.accel = ToEigen(m.accel());
      if (m.has_orientation()) {
        s.orientation = ToEigen(m.orientation());
      }
      d.sample = s;
      return d;
    }
    case wire::SensorMessage::kJoints: {
      const wire::Joints& m = message.joints();
      const auto sized = [&](int n, bool optional) {
        return static_cast<size_t>(n) == num_joints || (optional && n == 0);
      };
      if (!sized(m.q_size(), false) || !sized(m.dq_size(), true) || !sized(m.tau_size(), true))
        return Reject(d, WireReject::kWrongSize,
                      "joints sample with " + std::to_string(m.q_size()) + " angles, " +
                          std::to_string(m.dq_size()) + " velocities, " + std::to_string(m.tau_size()) +
                          " torques; the robot has " + std::to_string(num_joints) + " joints");
      if (!AllFinite(m.q()) || !AllFinite(m.dq()) || !AllFinite(m.tau()))
        return Reject(d, WireReject::kNonFinite, "joints sample with a non-finite field");
      JointSample s;
      s.t_ns = m.t_ns();
      s.q = ToVector(m.q());
      if (m.dq_size() > 0) s.dq = ToVector(m.dq());
      if (m.tau_size() > 0) s.tau = ToVector(m.tau());
      d.sample = s;
      return d;
    }
    case wire::SensorMessage::kFeet: {
      const wire::FootForce& m = message.feet();
      if (num_feet > 0 && static_cast<size_t>(m.force_size()) != num_feet)
        return Reject(d, WireReject::kWrongSize,
                      "foot force sample with " + std::to_string(m.force_size()) + " feet; the robot has " +
                          std::to_string(num_feet));
      if (!AllFinite(m.force()))
        return Reject(d, WireReject::kNonFinite, "foot force sample with a non-finite field");
      FootForceSample s;
      s.t_ns = m.t_ns();
      s.force = ToVector(m.force());
      d.sample = s;
      return d;
    }
    case wire::SensorMessage::kMocap: {
      const wire::Mocap& m = message.mocap();
      if (!Finite(m.p()) || !Finite(m.q()))
        return Reject(d, WireReject::kNonFinite, "mocap sample with a non-finite field");
      MocapSample s;
      s.t_ns = m.t_ns();
      s.object = m.object();
      s.p = ToEigen(m.p());
      s.q = ToEigen(m.q());
      d.sample = s;
      return d;
    }
    case wire::SensorMessage::kImage: {
      const wire::CameraImage& m = message.image();
      if (m.png().empty()) return Reject(d, WireReject::kWrongSize, "a camera image without pixels");
      CameraImageSample s;
      s.frame.t_ns = m.t_ns();
      s.frame.file = m.file().substr(0, 256);
      s.png = m.png();
      d.sample = std::move(s);
      return d;
    }
    case wire::SensorMessage::kEnd:
      d.end_of_stream = true;
      return d;
    case wire::SensorMessage::PAYLOAD_NOT_SET:
      break;
  }
  return Reject(d, WireReject::kNoPayload, "a SensorMessage without a payload");
}

namespace {

wire::SensorMessage WithHeader(uint64_t sequence, int64_t t_sent_ns) {
  wire::SensorMessage message;
  message.mutable_header()->set_schema_version(kWireSchemaVersion);
  message.mutable_header()->set_sequence(sequence);
  message.mutable_header()->set_t_sent_ns(t_sent_ns);
  return message;
}

struct Encoder {
  wire::SensorMessage* message;
  void operator()(const ImuSample* s) const {
    wire::Imu* m = message->mutable_imu();
    m->set_t_ns(s->t_ns);
    FromEigen(s->gyro, m->mutable_gyro());
    FromEigen(s->accel, m->mutable_accel());
    if (s->orientation) FromEigen(*s->orientation, m->mutable_orientation());
  }
  void operator()(const JointSample* s) const {
    wire::Joints* m = message->mutable_joints();
    m->set_t_ns(s->t_ns);
    FromVector(s->q, m->mutable_q());
    FromVector(s->dq, m->mutable_dq());
    FromVector(s->tau, m->mutable_tau());
  }
  void operator()(const FootForceSample* s) const {
    wire::FootForce* m = message->mutable_feet();
    m->set_t_ns(s->t_ns);
    FromVector(s->force, m->mutable_force());
  }
  void operator()(const MocapSample* s) const {
    wire::Mocap* m = message->mutable_mocap();
    m->set_t_ns(s->t_ns);
    m->set_object(s->object);
    FromEigen(s->p, m->mutable_p());
    FromEigen(s->q, m->mutable_q());
  }
  void operator()(const CameraFrame*) const {
    throw std::invalid_argument("EncodeSensorMessage: a camera frame needs its image (EncodeCameraImage)");
  }
};

}  // namespace

std::string EncodeSensorMessage(const Measurement& measurement, uint64_t sequence, int64_t t_sent_ns) {
  wire::SensorMessage message = WithHeader(sequence, t_sent_ns);
  std::visit(Encoder{&message}, measurement);
  return message.SerializeAsString();
}

std::string EncodeCameraImage(const CameraFrame& frame, const std::string& png, uint64_t sequence,
                              int64_t t_sent_ns) {
  wire::SensorMessage message = WithHeader(sequence, t_sent_ns);
  wire::CameraImage* m = message.mutable_image();
  m->set_t_ns(frame.t_ns);
  m->set_file(frame.file);
  m->set_png(png);
  return message.SerializeAsString();
}

std::string EncodeEndOfStream(uint64_t sequence, int64_t t_sent_ns) {
  wire::SensorMessage message = WithHeader(sequence, t_sent_ns);
  message.mutable_end();
  return message.SerializeAsString();
}

int64_t MonotonicNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace freedog
