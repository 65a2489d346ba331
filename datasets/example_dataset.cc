#include "datasets/example_dataset.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "datasets/random_stream.h"
#include "kinematics/gravity.h"

namespace freedog {
namespace {

constexpr int64_t kStartNs = 1000000000;  // 1 s: non-zero so "t == 0" bugs show
constexpr double kPi = 3.14159265358979323846;

// The body trajectory all sensors observe: forward at 0.1 m/s, swaying and yawing.
struct BodyMotion {
  double yaw_amplitude = 0.2, yaw_omega = 2.0 * kPi * 0.5;

  double Yaw(double t) const { return yaw_amplitude * std::sin(yaw_omega * t); }
  double YawRate(double t) const { return yaw_amplitude * yaw_omega * std::cos(yaw_omega * t); }
  Eigen::Vector3d Position(double t) const {
    return Eigen::Vector3d(0.1 * t, 0.02 * std::sin(2.0 * t), 0.15 + 0.005 * std::sin(6.0 * t));
  }
  Eigen::Vector3d Velocity(double t) const {
    return Eigen::Vector3d(0.1, 0.04 * std::cos(2.0 * t), 0.03 * std::cos(6.0 * t));
  }
  Eigen::Vector3d Acceleration(double t) const {
    return Eigen::Vector3d(0.0, -0.08 * std::sin(2.0 * t), -0.18 * std::sin(6.0 * t));
  }
  Eigen::Quaterniond Orientation(double t) const {
    return Eigen::Quaterniond(Eigen::AngleAxisd(Yaw(t), Eigen::Vector3d::UnitZ()));
  }
};

double Seconds(int64_t t_ns) { return static_cast<double>(t_ns - kStartNs) * 1e-9; }

// Stamps of a stream at `rate_hz` (dividing 1e9 exactly) over the duration.
std::vector<int64_t> Stamps(double duration_s, int64_t period_ns) {
  std::vector<int64_t> stamps;
  const int64_t end = kStartNs + static_cast<int64_t>(std::llround(duration_s * 1e9));
  for (int64_t t = kStartNs; t <= end; t += period_ns) stamps.push_back(t);
  return stamps;
}

cv::Mat MakeFrameImage(int index) {
  cv::Mat image(48, 64, CV_8UC3);
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      image.at<cv::Vec3b>(r, c) =
          cv::Vec3b(static_cast<uchar>(4 * c), static_cast<uchar>(5 * r), static_cast<uchar>(37 * index));
    }
  }
  const int x = (3 * index) % 48;
  cv::rectangle(image, cv::Rect(x, 16, 12, 12), cv::Scalar(255, 255, 255), cv::FILLED);
  return image;
}

}  // namespace

std::vector<std::string> LittleDogJointNames() {
  std::vector<std::string> names;
  for (const char* leg : {"fl", "fr", "hl", "hr"}) {
    for (const char* joint : {"hx", "hy", "k"}) names.push_back(std::string(leg) + "_" + joint);
  }
  return names;
}

std::vector<std::string> LittleDogFootNames() { return {"fl", "fr", "hl", "hr"}; }

Dataset MakeExampleDataset(const std::vector<std::string>& joint_names,
                           const std::vector<std::string>& foot_names, double duration_s, uint64_t seed) {
  RandomStream rng(seed, "example_dataset");
  const BodyMotion motion;
  const int n_joints = static_cast<int>(joint_names.size());
  const int n_feet = static_cast<int>(foot_names.size());
  Eigen::VectorXd joint_phase(n_joints), joint_offset(n_joints);
  for (int j = 0; j < n_joints; ++j) {
    joint_phase[j] = 2.0 * kPi * rng.Uniform(0.0, 1.0);
    joint_offset[j] = 0.5 * (rng.Uniform(0.0, 1.0) - 0.5);
  }
  const double gait_omega = 2.0 * kPi * 1.3;

  Dataset d;
  d.info.robot = "littledog";
  d.info.scenario = "example";
  d.info.seed = seed;
  d.info.rates_hz = {{"joints", 100.0}, {"imu", 100.0}, {"feet", 100.0},
                     {"mocap", 200.0},  {"cam0", 20.0}, {"truth_body", 200.0}};
  d.info.notes = "synthetic sinusoids from MakeExampleDataset";
  d.joint_names = joint_names;
  d.foot_names = foot_names;

  CameraIntrinsics K;
  K.image_width = 64;
  K.image_height = 48;
  K.fx = 52.0 + rng.Uniform(0.0, 1.0);
  K.fy = 52.0 + rng.Uniform(0.0, 1.0);
  K.cx = 31.5 + 0.1 * rng.Uniform(0.0, 1.0);
  K.cy = 23.5 + 0.1 * rng.Uniform(0.0, 1.0);
  K.distortion = {-0.1 * rng.Uniform(0.0, 1.0), 0.01 * rng.Uniform(0.0, 1.0), 1e-4, -2e-4, 0.001};
  StoredTransform T_b_c;
  T_b_c.translation = Eigen::Vector3d(0.12, 0.0, 0.05);
  // Camera looking forward and 20 degrees down: C's z along B's x.
  T_b_c.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitY()) *
                                      Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitZ()) *
                                      Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitX()));
  StoredTransform T_b_i;
  T_b_i.translation = Eigen::Vector3d(0.01, -0.02, 0.03);
  d.calibration.camera = K;
  d.calibration.T_b_c = T_b_c;
  d.calibration.td_s = -0.015;  // stamps 15 ms late
  d.calibration.T_b_i = T_b_i;
  d.calibration.noise = {{"gyro_noise_density", 1.7e-4},
                         {"accel_noise_density", 2.0e-3},
                         {"joint_angle_sigma", 1e-3},
                         {"mocap_position_sigma", 5e-4}};
  Calibration truth_calibration = d.calibration;
  truth_calibration.td_s = -0.0153;
  truth_calibration.camera->fx += 0.3;
  d.truth.calibration = truth_calibration;

  for (int64_t t_ns : Stamps(duration_s, 10000000)) {
    const double t = Seconds(t_ns);
    JointSample joints;
    joints.t_ns = t_ns;
    joints.q.resize(n_joints);
    joints.dq.resize(n_joints);
    joints.tau.resize(n_joints);
    for (int j = 0; j < n_joints; ++j) {
      const double angle = gait_omega * t + joint_phase[j];
      joints.q[j] = joint_offset[j] + 0.3 * std::sin(angle);
      joints.dq[j] = 0.3 * gait_omega * std::cos(angle);
      joints.tau[j] = 0.8 * std::sin(angle + 0.4);
    }
    d.joints.push_back(joints);

    ImuSample imu;
    imu.t_ns = t_ns;
    const Eigen::Quaterniond q_w_b = motion.Orientation(t);
    imu.gyro = Eigen::Vector3d(0.0, 0.0, motion.YawRate(t));
    imu.accel = q_w_b.conjugate() * (motion.Acceleration(t) + Eigen::Vector3d(0, 0, kGravity));
    imu.orientation = q_w_b;
    d.imu.push_back(imu);

    FootForceSample feet;
    feet.t_ns = t_ns;
    feet.force.resize(n_feet);
    ContactSample contact;
    contact.t_ns = t_ns;
    contact.contact.resize(n_feet);
    contact.slip_m.resize(n_feet);
    for (int k = 0; k < n_feet; ++k) {
      // Trot-like: diagonal pairs alternate, each foot loaded half of the cycle.
      const double load = std::sin(gait_omega * t + kPi * (k % 2 == (k / 2) % 2 ? 0 : 1));
      feet.force[k] = load > 0.0 ? 6.0 * load : 0.0;
      contact.contact[k] = load > 0.0;
      contact.slip_m[k] = 1e-4 * t * (k + 1);
    }
    d.feet.push_back(feet);
    d.truth.contacts.push_back(contact);
  }

  const Eigen::Quaterniond q_w_board(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()));
  for (int64_t t_ns : Stamps(duration_s, 5000000)) {
    const double t = Seconds(t_ns);
    MocapSample body;
    body.t_ns = t_ns;
    body.object = kMocapBodyObject;
    body.p = motion.Position(t);
    body.q = motion.Orientation(t);
    d.mocap.push_back(body);
    MocapSample board;
    board.t_ns = t_ns;
    board.object = "board";
    board.p = Eigen::Vector3d(1.0, 0.05, 0.0) + 1e-4 * Eigen::Vector3d(rng.Uniform(0.0, 1.0), 0, 0);
    board.q = q_w_board;
    d.mocap.push_back(board);

    BodyStateSample state;
    state.t_ns = t_ns;
    state.p_w_b = motion.Position(t);
    state.q_w_b = motion.Orientation(t);
    state.v_w_b = motion.Velocity(t);
    state.w_b = Eigen::Vector3d(0.0, 0.0, motion.YawRate(t));
    d.truth.body.push_back(state);
  }

  int index = 0;
  for (int64_t t_ns : Stamps(duration_s, 50000000)) {
    CameraFrame frame;
    frame.t_ns = t_ns;
    char name[32];
    std::snprintf(name, sizeof(name), "%06d.png", index);
    frame.file = name;
    d.frames.push_back(frame);
    FrameImage image;
    image.pixels = MakeFrameImage(index);
    d.frame_images.push_back(image);
    ++index;
  }
  return d;
}

}  // namespace freedog
