// The wire codec: every sample type survives a round trip bit for bit, and every malformed
// message is rejected with its reason, never thrown and never half-used.
#include "online/sensor_codec.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "freedog.pb.h"

namespace freedog {
namespace {

DecodedSensor Decode(const std::string& bytes, size_t joints = 3, size_t feet = 2) {
  return DecodeSensorMessage(bytes.data(), bytes.size(), joints, feet);
}

TEST(SensorCodec, EverySampleSurvivesARoundTripBitForBit) {
  ImuSample imu;
  imu.t_ns = 1234567890123;
  imu.gyro = Eigen::Vector3d(0.1, -0.2, 1.0 / 3.0);
  imu.accel = Eigen::Vector3d(9.81, 1e-300, -0.0);
  imu.orientation = Eigen::Quaterniond(0.9, 0.1, -0.3, 0.2);  // not normalised: kept as sent
  DecodedSensor d = Decode(EncodeSensorMessage(&imu, 7, 42));
  ASSERT_EQ(d.reject, WireReject::kNone) << d.detail;
  EXPECT_EQ(d.sequence, 7u);
  EXPECT_EQ(d.t_sent_ns, 42);
  const ImuSample& i = std::get<ImuSample>(*d.sample);
  EXPECT_EQ(i.t_ns, imu.t_ns);
  EXPECT_EQ(i.gyro, imu.gyro);
  EXPECT_EQ(i.accel, imu.accel);
  ASSERT_TRUE(i.orientation.has_value());
  EXPECT_EQ(i.orientation->coeffs(), imu.orientation->coeffs());
  imu.orientation.reset();
  EXPECT_FALSE(std::get<ImuSample>(*Decode(EncodeSensorMessage(&imu, 8, 0)).sample).orientation.has_value());

  JointSample joints;
  joints.t_ns = 10;
  joints.q = Eigen::Vector3d(0.1, 0.2, 0.3);
  joints.tau = Eigen::Vector3d(1, 2, 3);
  d = Decode(EncodeSensorMessage(&joints, 9, 0));
  ASSERT_EQ(d.reject, WireReject::kNone) << d.detail;
  const JointSample& j = std::get<JointSample>(*d.sample);
  EXPECT_EQ(j.q, joints.q);
  EXPECT_EQ(j.dq.size(), 0);  // not measured stays not measured
  EXPECT_EQ(j.tau, joints.tau);

  FootForceSample feet;
  feet.t_ns = 11;
  feet.force = Eigen::Vector2d(3.5, 0.0);
  d = Decode(EncodeSensorMessage(&feet, 10, 0));
  ASSERT_EQ(d.reject, WireReject::kNone) << d.detail;
  EXPECT_EQ(std::get<FootForceSample>(*d.sample).force, feet.force);

  MocapSample mocap;
  mocap.t_ns = 12;
  mocap.object = "body";
  mocap.p = Eigen::Vector3d(1, 2, 3);
  mocap.q = Eigen::Quaterniond(0, 1, 0, 0);
  d = Decode(EncodeSensorMessage(&mocap, 11, 0));
  ASSERT_EQ(d.reject, WireReject::kNone) << d.detail;
  EXPECT_EQ(std::get<MocapSample>(*d.sample).object, "body");
  EXPECT_EQ(std::get<MocapSample>(*d.sample).q.coeffs(), mocap.q.coeffs());

  d = Decode(EncodeEndOfStream(12, 0));
  EXPECT_EQ(d.reject, WireReject::kNone);
  EXPECT_TRUE(d.end_of_stream);
  EXPECT_FALSE(d.sample.has_value());

  CameraFrame frame;
  frame.t_ns = 66666667;
  frame.file = "000001.png";
  EXPECT_THROW(EncodeSensorMessage(&frame, 0, 0), std::invalid_argument);  // needs its image
  const std::string png("\x89PNG\r\n\x1a\n not really, but bytes", 30);
  d = Decode(EncodeCameraImage(frame, png, 13, 0));
  ASSERT_EQ(d.reject, WireReject::kNone) << d.detail;
  const CameraImageSample& image = std::get<CameraImageSample>(*d.sample);
  EXPECT_EQ(image.frame.t_ns, frame.t_ns);
  EXPECT_EQ(image.frame.file, frame.file);
  EXPECT_EQ(image.png, png);
  EXPECT_EQ(std::get<const CameraFrame*>(AsMeasurement(*d.sample)), &image.frame);
  EXPECT_STREQ(StreamName(*d.sample), "camera");
  EXPECT_EQ(Decode(EncodeCameraImage(frame, "", 14, 0)).reject, WireReject::kWrongSize);
}

TEST(SensorCodec, RejectsWhatAnEstimatorMustNotSeeWithItsReason) {
  JointSample joints;
  joints.t_ns = 10;
  joints.q = Eigen::Vector3d(0.1, 0.2, 0.3);
  const std::string good = EncodeSensorMessage(&joints, 1, 0);
  // Truncated, garbage, empty-bytes-but-valid (a message with nothing in it).
  EXPECT_EQ(Decode(good.substr(0, good.size() - 3)).reject, WireReject::kMalformed);
  EXPECT_EQ(Decode(std::string("\xff\xff\xff\xff\xff", 5)).reject, WireReject::kMalformed);
  wire::SensorMessage empty;
  empty.mutable_header()->set_schema_version(kWireSchemaVersion);
  EXPECT_EQ(Decode(empty.SerializeAsString()).reject, WireReject::kNoPayload);
  // A version from the future.
  wire::SensorMessage future;
  future.ParseFromString(good);
  future.mutable_header()->set_schema_version(2);
  const DecodedSensor v2 = Decode(future.SerializeAsString());
  EXPECT_EQ(v2.reject, WireReject::kUnknownVersion);
  EXPECT_NE(v2.detail.find("version 2"), std::string::npos) << v2.detail;
  // NaN and infinity anywhere.
  JointSample nan = joints;
  nan.q[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(Decode(EncodeSensorMessage(&nan, 2, 0)).reject, WireReject::kNonFinite);
  ImuSample imu;
  imu.accel.z() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(Decode(EncodeSensorMessage(&imu, 3, 0)).reject, WireReject::kNonFinite);
  imu.accel.z() = 9.8;
  imu.orientation = Eigen::Quaterniond(std::nan(""), 0, 0, 0);
  EXPECT_EQ(Decode(EncodeSensorMessage(&imu, 4, 0)).reject, WireReject::kNonFinite);
  // The robot's sizes: 3 joints, 2 feet here.
  JointSample short_q = joints;
  short_q.q = Eigen::Vector2d(0.1, 0.2);
  const DecodedSensor wrong = Decode(EncodeSensorMessage(&short_q, 5, 0));
  EXPECT_EQ(wrong.reject, WireReject::kWrongSize);
  EXPECT_NE(wrong.detail.find("2 angles"), std::string::npos) << wrong.detail;
  JointSample odd_dq = joints;
  odd_dq.dq = Eigen::Vector2d(0.1, 0.2);
  EXPECT_EQ(Decode(EncodeSensorMessage(&odd_dq, 6, 0)).reject, WireReject::kWrongSize);
  FootForceSample feet;
  feet.force = Eigen::Vector3d(1, 2, 3);
  EXPECT_EQ(Decode(EncodeSensorMessage(&feet, 7, 0)).reject, WireReject::kWrongSize);
  EXPECT_STREQ(WireRejectName(WireReject::kWrongSize), "wrong_size");
}

}  // namespace
}  // namespace freedog
