// The camera in the simulation loop: frame timing (td sign, jitter, the §5.2.3 re-delivery
// fault), the calibration files, and images rendered from the pose at the true exposure time.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <tuple>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "datasets/sim/camera_frame_schedule.h"
#include "datasets/sim/render/camera_renderer.h"
#include "datasets/sim/sim_camera.h"
#include "datasets/sim/sim_scene.h"
#include "datasets/sim/simulation.h"
#include "vision/camera_model.h"

namespace freedog {
namespace {

namespace fs = std::filesystem;

TEST(SimCameraSchedule, UsbStampsSixtyMillisecondsAfterExposure) {
  SimCameraOptions usb;
  ASSERT_TRUE(CameraPreset("usb", &usb));
  EXPECT_DOUBLE_EQ(usb.rate_hz, 15.0);
  EXPECT_DOUBLE_EQ(usb.td_s, -0.060);
  EXPECT_EQ(usb.image_width, 640);
  EXPECT_EQ(usb.image_height, 480);
  const std::vector<CameraFrameTiming> frames = ScheduleCameraFrames(usb, 20.0, 3);
  ASSERT_EQ(frames.size(), 301u);  // 0, 1/15, ..., 20 s
  double sum = 0.0, sum2 = 0.0;
  for (size_t i = 0; i < frames.size(); ++i) {
    const CameraFrameTiming& f = frames[i];
    EXPECT_FALSE(f.redelivered);
    EXPECT_EQ(f.source, static_cast<int>(i));
    // t_true = t_stamp + td: the stamp is 60 ms (plus jitter) after the exposure.
    const double offset_s = (f.t_stamp_ns - f.t_exposure_ns) * 1e-9;
    sum += offset_s;
    sum2 += offset_s * offset_s;
    EXPECT_GE(f.t_arrival_ns, std::max(f.t_stamp_ns, f.t_exposure_ns));
    if (i > 0) {
      EXPECT_GT(f.t_arrival_ns, frames[i - 1].t_arrival_ns);
    }
  }
  const double mean = sum / frames.size();
  const double sigma = std::sqrt(sum2 / frames.size() - mean * mean);
  EXPECT_NEAR(mean, -usb.td_s, 0.001);
  EXPECT_NEAR(sigma, usb.stamp_jitter_sigma_s, 0.0006);
}

TEST(SimCameraSchedule, FirewireRunsAheadAndRedeliversOldFramesWithTheirOldStamps) {
  SimCameraOptions fw;
  ASSERT_TRUE(CameraPreset("firewire", &fw));
  EXPECT_DOUBLE_EQ(fw.rate_hz, 30.0);
  EXPECT_DOUBLE_EQ(fw.td_s, 0.030);
  EXPECT_GT(fw.stale_rate_hz, 0.0);  // on, and rare
  EXPECT_LT(fw.stale_rate_hz, 0.2);
  fw.stale_rate_hz = 2.0;  // often, for the test
  const std::vector<CameraFrameTiming> frames = ScheduleCameraFrames(fw, 30.0, 5);
  int stale = 0, backwards = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    const CameraFrameTiming& f = frames[i];
    EXPECT_GE(f.t_stamp_ns, 0);
    if (i > 0) {
      EXPECT_GT(f.t_arrival_ns, frames[i - 1].t_arrival_ns);
      backwards += f.t_stamp_ns < frames[i - 1].t_stamp_ns;
    }
    if (!f.redelivered) {
      // A camera ahead of the state stream: the stamp precedes the exposure by ~30 ms.
      EXPECT_NEAR((f.t_exposure_ns - f.t_stamp_ns) * 1e-9, fw.td_s, 0.002);
      continue;
    }
    ++stale;
    // The old frame: same stamp and image as its first delivery, up to a second old.
    const CameraFrameTiming& original =
        *std::find_if(frames.begin(), frames.end(),
                      [&](const CameraFrameTiming& g) { return !g.redelivered && g.source == f.source; });
    EXPECT_EQ(f.t_stamp_ns, original.t_stamp_ns);
    const double age_s = (f.t_arrival_ns - original.t_arrival_ns) * 1e-9;
    EXPECT_GE(age_s, fw.stale_min_age_s);
    EXPECT_LE(age_s, fw.stale_max_age_s + 1.0 / fw.rate_hz);
  }
  // About rate * duration re-deliveries (binomial: 60 +- 8).
  EXPECT_GT(stale, 35);
  EXPECT_LT(stale, 90);
  EXPECT_EQ(backwards, stale);
  // Deterministic per seed.
  const std::vector<CameraFrameTiming> again = ScheduleCameraFrames(fw, 30.0, 5);
  ASSERT_EQ(again.size(), frames.size());
  for (size_t i = 0; i < frames.size(); ++i) EXPECT_EQ(again[i].t_stamp_ns, frames[i].t_stamp_ns);
}

TEST(SimCameraSchedule, LateFramesArriveBehindLaterOnesAndChangeNothingElse) {
  // 3 late frames a second at 15 fps, 0.2 s late (three periods): each is overtaken by the
  // frames exposed after it, and the stamps, exposures and the re-delivery fault's draws stay
  // those of the schedule without the fault (late deliveries have their own random stream).
  SimCameraOptions usb;
  ASSERT_TRUE(CameraPreset("usb", &usb));
  usb.stale_rate_hz = 1.0;
  const std::vector<CameraFrameTiming> on_time = ScheduleCameraFrames(usb, 30.0, 3);
  usb.late_rate_hz = 3.0;
  const std::vector<CameraFrameTiming> frames = ScheduleCameraFrames(usb, 30.0, 3);
  ASSERT_EQ(frames.size(), on_time.size());
  auto key = [](const CameraFrameTiming& f) {
    return std::make_tuple(f.source, f.redelivered, f.t_stamp_ns);
  };
  std::vector<std::tuple<int, bool, int64_t>> a, b;
  for (const CameraFrameTiming& f : frames) a.push_back(key(f));
  for (const CameraFrameTiming& f : on_time) b.push_back(key(f));
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  EXPECT_EQ(a, b);
  int overtaken = 0;
  int64_t newest_fresh_stamp = -1;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (i > 0) {
      EXPECT_GT(frames[i].t_arrival_ns, frames[i - 1].t_arrival_ns);
    }
    if (frames[i].redelivered) continue;
    // A fresh frame with a stamp older than a fresh one already delivered: a late one (the
    // 3 ms stamp jitter cannot reorder frames 67 ms apart).
    if (frames[i].t_stamp_ns < newest_fresh_stamp) ++overtaken;
    newest_fresh_stamp = std::max(newest_fresh_stamp, frames[i].t_stamp_ns);
  }
  // 90 +- 9 late frames in 30 s (binomial, 450 frames at p = 0.2); two late neighbours can
  // hide one another, so the bound below is loose.
  EXPECT_GT(overtaken, 55);
  EXPECT_LT(overtaken, 120);
}

// A short trot with a small firewire camera and an exaggerated latency: the images show the
// scene at t_stamp + td (the documented sign), calibration.yaml is a perturbed copy of the
// truth, re-delivered rows name old files, and the dataset survives a write/read.
TEST(SimCameraInTheLoop, ImagesShowTheSceneAtStampPlusTd) {
  const RobotModel robot = RobotModel::LittleDog();
  SimScenarioOptions options = ScenarioPreset("trot_straight");
  options.trot.cycles = 4;
  std::string error;
  ASSERT_TRUE(SetCameraPreset(&options, "firewire", &error)) << error;
  options.camera_options.image_width = 160;
  options.camera_options.image_height = 120;
  options.camera_options.td_s = -0.15;
  options.camera_options.stamp_jitter_sigma_s = 0.0;
  options.camera_options.noise_sigma = 0.0;
  options.camera_options.stale_rate_hz = 3.0;
  ASSERT_TRUE(options.IsValid(&error)) << error;
  const SimResult r = RunSimulation(robot, options, 2);
  const Dataset& d = r.dataset;
  std::cout << r.summary.BriefReport() << "\n";
  ASSERT_GT(d.frames.size(), 80u);
  EXPECT_EQ(r.summary.camera_frames, static_cast<int>(d.frames.size()));
  EXPECT_GT(r.summary.stale_frames, 3);
  EXPECT_DOUBLE_EQ(d.info.rates_hz.at("cam0"), 30.0);

  // Calibration: truth exact, nominal within the documented bounds.
  ASSERT_TRUE(d.truth.calibration && d.truth.calibration->camera && d.calibration.camera);
  EXPECT_DOUBLE_EQ(*d.truth.calibration->td_s, -0.15);
  EXPECT_EQ(d.truth.calibration->camera->image_width, 160);
  // T_b_c: calibration.yaml states the described mount, the truth is the mount as drawn for
  // this seed, within the draw's bounds (and off it: the draw is not zero).
  const Rigid3d T_b_c = robot.T_b_c();
  EXPECT_LT((d.calibration.T_b_c->translation - T_b_c.t).norm(), 1e-12);
  const Eigen::Vector3d dt = d.truth.calibration->T_b_c->translation - T_b_c.t;
  EXPECT_LE(dt.cwiseAbs().maxCoeff(), options.camera_options.mount_translation_error_m);
  EXPECT_GT(dt.norm(), 1e-4);
  const double angle = d.truth.calibration->T_b_c->rotation.angularDistance(T_b_c.q);
  EXPECT_LE(angle, std::sqrt(3.0) * options.camera_options.mount_rotation_error_rad + 1e-12);
  EXPECT_NE(*d.calibration.td_s, *d.truth.calibration->td_s);
  EXPECT_LE(std::abs(*d.calibration.td_s - *d.truth.calibration->td_s),
            options.camera_options.nominal_td_error_s);
  EXPECT_LE(std::abs(d.calibration.camera->fx / d.truth.calibration->camera->fx - 1.0),
            options.camera_options.nominal_focal_error);

  // Rows in arrival order; a stale row repeats an earlier row's file and stamp.
  std::map<std::string, int64_t> stamp_of;
  int repeats = 0;
  for (size_t i = 0; i < d.frames.size(); ++i) {
    ASSERT_TRUE(d.frames[i].t_arrival_ns.has_value());
    if (i > 0) {
      EXPECT_GT(*d.frames[i].t_arrival_ns, *d.frames[i - 1].t_arrival_ns);
    }
    const auto it = stamp_of.find(d.frames[i].file);
    if (it != stamp_of.end()) {
      ++repeats;
      EXPECT_EQ(it->second, d.frames[i].t_ns);
    }
    stamp_of.emplace(d.frames[i].file, d.frames[i].t_ns);
  }
  EXPECT_EQ(repeats, r.summary.stale_frames);

  // Re-render a fresh frame from the true body pose at t_stamp + td and at t_stamp: the
  // first matches the dataset's image, the second (15 cm/s x 150 ms off) does not.
  const PinholeRadtand camera = FromIntrinsics(*d.truth.calibration->camera);
  CameraRendererOptions renderer_options;
  renderer_options.image_width = 160;
  renderer_options.image_height = 120;
  renderer_options.supersampling = options.camera_options.supersampling;
  const CameraRenderer renderer(camera, renderer_options);
  // The scene is laid out from the described mount; the camera looks through the true one.
  const RenderScene scene = MakeSimScene(
      options.scene, Rigid3d(Eigen::Quaterniond::Identity(), d.truth.body.front().p_w_b) * T_b_c, 2);
  const Rigid3d T_b_c_true(d.truth.calibration->T_b_c->rotation, d.truth.calibration->T_b_c->translation);
  auto pose_at = [&](int64_t t_ns) {
    // truth/body.csv is at the physics rate; interpolate as the simulator does.
    const BodyStateSample* a = &d.truth.body.front();
    const BodyStateSample* b = a;
    for (const BodyStateSample& s : d.truth.body) {
      if (s.t_ns <= t_ns) a = &s;
      if (s.t_ns >= t_ns) {
        b = &s;
        break;
      }
    }
    const double u = b->t_ns > a->t_ns ? static_cast<double>(t_ns - a->t_ns) / (b->t_ns - a->t_ns) : 0.0;
    return Rigid3d(a->q_w_b.slerp(u, b->q_w_b).normalized(), a->p_w_b + u * (b->p_w_b - a->p_w_b)) *
           T_b_c_true;
  };
  const size_t k = d.frames.size() / 2;  // mid-walk, at full speed
  const CameraFrame& frame = d.frames[k];
  const cv::Mat& image = d.frame_images[k].pixels;
  ASSERT_FALSE(image.empty());
  const int64_t t_true = CameraTrueTimeNs(frame.t_ns, *d.truth.calibration->td_s);
  const cv::Mat at_true = renderer.Render(scene, pose_at(t_true));
  const cv::Mat at_stamp = renderer.Render(scene, pose_at(frame.t_ns));
  const double err_true = cv::norm(image, at_true, cv::NORM_L1) / image.total();
  const double err_stamp = cv::norm(image, at_stamp, cv::NORM_L1) / image.total();
  EXPECT_LT(err_true, 0.5);
  EXPECT_GT(err_stamp, 5.0 * err_true + 1.0);

  // Write and read back: the re-delivered rows survive.
  const fs::path dir = fs::temp_directory_path() / ("freedog_sim_camera_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  WriteDataset(d, dir.string());
  const Dataset read = ReadDataset(dir.string());
  fs::remove_all(dir);
  ASSERT_EQ(read.frames.size(), d.frames.size());
  for (size_t i = 0; i < d.frames.size(); ++i) {
    EXPECT_EQ(read.frames[i].t_ns, d.frames[i].t_ns);
    EXPECT_EQ(read.frames[i].t_arrival_ns, d.frames[i].t_arrival_ns);
  }
}

TEST(SimCameraInTheLoop, FramesStreamToAFolderWhenAsked) {
  SimScenarioOptions options = ScenarioPreset("stand");
  options.oscillation.duration_s = 0.5;
  std::string error;
  ASSERT_TRUE(SetCameraPreset(&options, "usb", &error));
  options.camera_options.image_width = 32;
  options.camera_options.image_height = 24;
  const fs::path dir = fs::temp_directory_path() / ("freedog_sim_frames_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  SimOutputOptions output;
  output.frame_dir = dir.string();
  const SimResult r = RunSimulation(RobotModel::LittleDog(), options, 1, {}, output);
  ASSERT_FALSE(r.dataset.frames.empty());
  for (const FrameImage& image : r.dataset.frame_images) {
    EXPECT_TRUE(image.pixels.empty());
    EXPECT_TRUE(fs::is_regular_file(image.source_png)) << image.source_png;
  }
  fs::remove_all(dir);
}

// The true mount: the description's T_b_c moved by a per-seed draw within the bounds, the
// same for the same seed, and exactly the offset when the draw is off (as --set
// camera.mount_*=... gives it).
TEST(SimCameraMount, DrawnPerSeedOrSetExactly) {
  const Rigid3d described = RobotModel::LittleDog().T_b_c();
  SimCameraOptions o;
  const Rigid3d a = TrueCameraMount(described, o, 3), b = TrueCameraMount(described, o, 4);
  EXPECT_LT((TrueCameraMount(described, o, 3).t - a.t).norm(), 1e-15);
  EXPECT_GT((a.t - b.t).norm(), 1e-4);
  EXPECT_LE((a.t - described.t).cwiseAbs().maxCoeff(), o.mount_translation_error_m);
  EXPECT_LE(a.q.angularDistance(described.q), std::sqrt(3.0) * o.mount_rotation_error_rad + 1e-12);
  o.mount_translation_error_m = 0.0;
  o.mount_rotation_error_rad = 0.0;
  o.mount_offset_m = Eigen::Vector3d(0.003, 0.0, -0.002);
  o.mount_offset_rad = Eigen::Vector3d(0.0, 0.01, 0.0);
  const Rigid3d set = TrueCameraMount(described, o, 3);
  EXPECT_LT((set.t - described.t - o.mount_offset_m).norm(), 1e-15);
  // About the camera's own y axis: R_true = R Exp(dr).
  const Eigen::Quaterniond turn = described.q.conjugate() * set.q;
  EXPECT_NEAR(Eigen::AngleAxisd(turn).angle(), 0.01, 1e-12);
  EXPECT_NEAR(std::abs(Eigen::AngleAxisd(turn).axis().y()), 1.0, 1e-9);
  o.mount_offset_rad = Eigen::Vector3d(0.0, 0.6, 0.0);
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("mount"), std::string::npos) << error;
}

TEST(SimCameraInTheLoop, OptionsAreChecked) {
  SimScenarioOptions options = ScenarioPreset("walk_straight");
  std::string error;
  EXPECT_FALSE(SetCameraPreset(&options, "kinect", &error));
  EXPECT_NE(error.find("kinect"), std::string::npos);
  EXPECT_TRUE(SetScenarioOption(&options, "camera", "usb", &error)) << error;
  EXPECT_EQ(options.camera, "usb");
  EXPECT_DOUBLE_EQ(options.camera_options.rate_hz, 15.0);
  EXPECT_TRUE(options.IsValid(&error)) << error;
  EXPECT_TRUE(SetScenarioOption(&options, "camera.stale_rate", "-1", &error));
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("stale_rate"), std::string::npos);
}

}  // namespace
}  // namespace freedog
