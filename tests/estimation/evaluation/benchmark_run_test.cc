// The benchmark runner and its report on an estimator whose error is known by construction:
// it echoes the mocap body pose with a drift growing at 1 cm/s along y.
#include "estimation/evaluation/benchmark_run.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "datasets/example_dataset.h"
#include "estimation/estimator_registry.h"
#include "estimation/evaluation/benchmark_report.h"

namespace freedog {
namespace {

constexpr double kDriftMps = 0.01;

class DriftingEcho : public Estimator {
 public:
  void Initialize(const EstimatorSetup& setup) override {
    t0_ = setup.initial_pose.t_ns;
    trajectory_.clear();
  }
  void Add(const Measurement& m) override {
    ++health_.measurements;
    if (const auto* mocap = std::get_if<const MocapSample*>(&m)) {
      if ((*mocap)->object != kMocapBodyObject || (*mocap)->t_ns < t0_) return;
      StampedPose p{(*mocap)->t_ns, (*mocap)->p, (*mocap)->q};
      p.p.y() += kDriftMps * 1e-9 * static_cast<double>(p.t_ns - t0_);
      trajectory_.push_back(p);
    }
  }
  const std::vector<StampedPose>& trajectory() const override { return trajectory_; }
  const EstimatorHealth& health() const override { return health_; }

 private:
  int64_t t0_ = 0;
  std::vector<StampedPose> trajectory_;
  EstimatorHealth health_;
};

Dataset Example(double seconds, uint64_t seed) {
  return MakeExampleDataset(LittleDogJointNames(), LittleDogFootNames(), seconds, seed);
}

TEST(BenchmarkRunTest, ScoresAKnownDrift) {
  const RobotModel robot = RobotModel::LittleDog();
  const Dataset dataset = Example(10.0, 1);
  DriftingEcho estimator;
  const BenchmarkRun run = RunBenchmark(dataset, "example", robot, "echo", estimator);
  const BenchmarkRecord& r = run.record;
  EXPECT_EQ(r.reference, "mocap");
  EXPECT_EQ(r.scenario, dataset.info.scenario);
  // 10 s at 1 cm/s: 10 cm at the end, which is also the largest error (exact arithmetic
  // up to the nanosecond stamps).
  EXPECT_NEAR(r.duration_s, 10.0, 1e-9);
  EXPECT_NEAR(r.final_error_m, 0.10, 1e-9);
  EXPECT_NEAR(r.max_error_m, 0.10, 1e-9);
  EXPECT_NEAR(r.drift_pct, 100.0 * 0.10 / r.distance_m, 1e-9);
  // The example body moves forward at 0.1 m/s (1 m in 10 s) while swaying sideways and
  // bobbing, so its path is a little longer than 1 m; the sway adds about 6 %.
  EXPECT_GT(r.distance_m, 1.0);
  EXPECT_LT(r.distance_m, 1.1);
  // Start to end: 1 m forward plus the sway's end offset (0.02 sin(20) = 1.8 cm).
  EXPECT_NEAR(r.displacement_m, 1.0, 0.002);
  EXPECT_NEAR(r.drift_pct_of_displacement, 100.0 * 0.10 / r.displacement_m, 1e-9);
  // A linear drift is not removed by a rigid alignment, only reduced: ATE is positive and
  // below the final error.
  EXPECT_GT(r.ate_rmse_m, 0.0);
  EXPECT_LT(r.ate_rmse_m, r.final_error_m);
  EXPECT_GT(r.realtime_factor, 0.0);
  ASSERT_EQ(run.error_m.size(), run.error_time_s.size());
  EXPECT_NEAR(run.error_m.back(), 0.10, 1e-9);
}

TEST(BenchmarkRunTest, RefusesADatasetWithoutReference) {
  const RobotModel robot = RobotModel::LittleDog();
  Dataset dataset = Example(1.0, 2);
  dataset.mocap.clear();
  dataset.truth.body.clear();
  DriftingEcho estimator;
  EXPECT_THROW(RunBenchmark(dataset, "bare", robot, "echo", estimator), std::invalid_argument);
}

TEST(BenchmarkReportTest, JsonAndMarkdownCarryTheFigures) {
  const RobotModel robot = RobotModel::LittleDog();
  std::vector<BenchmarkRecord> records;
  std::vector<BenchmarkRun> runs;
  for (uint64_t seed : {1u, 2u, 3u}) {
    Dataset dataset = Example(4.0, seed);
    DriftingEcho estimator;
    runs.push_back(RunBenchmark(dataset, "example_" + std::to_string(seed), robot, "naive", estimator));
    records.push_back(runs.back().record);
  }
  const std::string json = ResultsJson(records);
  EXPECT_NE(json.find("\"estimator\": \"naive\""), std::string::npos);
  // 4 s at 1 cm/s; the shortest exact text of the double is 0.039999999999999994.
  EXPECT_NE(json.find("\"final_error_m\": 0.0399999999999"), std::string::npos) << json;
  const std::string md = ResultsMarkdown(records);
  // One row for the three seeds, median 4.00 cm, and the thesis's 14 cm beside it.
  EXPECT_NE(md.find("| naive | 3 |"), std::string::npos) << md;
  EXPECT_NE(md.find("4.00 (4.00–4.00)"), std::string::npos) << md;
  EXPECT_NE(md.find("| 14 |"), std::string::npos) << md;
  // No camera calibrated: no camera table; with one, its row in the units of the header.
  EXPECT_EQ(md.find("Camera calibrated online"), std::string::npos) << md;
  BenchmarkRecord camera = records.front();
  camera.estimator = "fused_leg_imu_markers";
  camera.camera.reported = true;
  camera.camera.T_b_c_position_error_m = 0.0048;
  camera.camera.T_b_c_rotation_error_rad = 0.002;
  camera.camera.td_error_s = 0.00037;
  camera.camera.nees = 21.0;
  camera.camera.error_with_markers_rms_m = 0.0054;
  camera.camera.error_without_markers_rms_m = 0.0143;
  const std::string with_camera = ResultsMarkdown({camera});
  EXPECT_NE(
      with_camera.find("| example_1 | fused_leg_imu_markers | 4.80 | 0.115 | 0.37 | 21.0 | 5.40 | 14.30 |"),
      std::string::npos)
      << with_camera;
  EXPECT_NE(ResultsJson({camera}).find("\"td_error_s\": 0.00037"), std::string::npos);
  // Each scored marker is listed with its errors.
  MarkerError marker;
  marker.family = "color_band";
  marker.id = 3;
  marker.observations = 67;
  marker.position_error_m = 0.0141;
  marker.rotation_error_rad = 0.0012;
  marker.position_nees = 3.6;
  camera.camera.marker_errors = {marker};
  const nlohmann::json parsed = nlohmann::json::parse(ResultsJson({camera}));
  const nlohmann::json& listed = parsed["records"][0]["camera"]["marker_errors"];
  ASSERT_EQ(listed.size(), 1u);
  EXPECT_EQ(listed[0]["id"], 3);
  EXPECT_EQ(listed[0]["observations"], 67);
  EXPECT_DOUBLE_EQ(listed[0]["position_error_m"].get<double>(), 0.0141);
  EXPECT_DOUBLE_EQ(listed[0]["position_nees"].get<double>(), 3.6);

  const std::filesystem::path png =
      std::filesystem::temp_directory_path() / ("freedog_bench_plot_" + std::to_string(::getpid()) + ".png");
  WriteErrorPlot(Example(4.0, 1), "example_1", {runs.front()}, png.string());
  EXPECT_GT(std::filesystem::file_size(png), 1000u);
  std::filesystem::remove(png);
}

TEST(BenchmarkReportTest, CameraCalibrationCsvHasARowPerEstimateAndTheTruthErrors) {
  Dataset d = Example(2.0, 1);
  StoredTransform T_b_c;
  T_b_c.translation = Eigen::Vector3d(0.1, 0.0, 0.05);
  T_b_c.rotation = Eigen::Quaterniond::Identity();
  Calibration truth;
  truth.T_b_c = T_b_c;
  truth.td_s = -0.06;
  d.truth.calibration = truth;
  CameraCalibrationEstimate a, b;
  a.t_ns = d.joints.front().t_ns + 500000000;   // 0.5 s in
  a.p_b_c = Eigen::Vector3d(0.1, 0.003, 0.05);  // 3 mm off
  a.td_s = -0.05;                               // 10 ms off
  a.extrinsic_held = true;
  b = a;
  b.t_ns += 1000000000;
  b.q_b_c = Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitZ()));
  b.covariance.setIdentity();
  b.covariance *= 4e-6;  // sigma 2 mm (2 mrad, 2 ms)
  b.td_held = true;
  const std::filesystem::path csv =
      std::filesystem::temp_directory_path() / ("freedog_camera_" + std::to_string(::getpid()) + ".csv");
  WriteCameraCalibrationCsv(d, {a, b}, csv.string());
  std::ifstream in(csv);
  std::string header, row_a, row_b, extra;
  std::getline(in, header);
  std::getline(in, row_a);
  std::getline(in, row_b);
  EXPECT_FALSE(std::getline(in, extra));
  std::filesystem::remove(csv);
  EXPECT_EQ(header,
            "t_s,x,y,z,qx,qy,qz,qw,td_s,sigma_x,sigma_y,sigma_z,sigma_rx,sigma_ry,sigma_rz,sigma_td,"
            "extrinsic_held,td_held,position_error_m,rotation_error_rad,td_error_s");
  const auto fields = [](const std::string& row) {
    std::vector<std::string> out;
    std::stringstream stream(row);
    std::string f;
    while (std::getline(stream, f, ',')) out.push_back(f);
    if (!row.empty() && row.back() == ',') out.push_back("");
    return out;
  };
  const std::vector<std::string> fa = fields(row_a), fb = fields(row_b);
  ASSERT_EQ(fa.size(), 21u) << row_a;
  ASSERT_EQ(fb.size(), 21u) << row_b;
  EXPECT_EQ(fa[0], "0.500000");  // seconds since the first joint sample
  EXPECT_EQ(fb[0], "1.500000");
  EXPECT_DOUBLE_EQ(std::stod(fa[2]), 0.003);
  EXPECT_DOUBLE_EQ(std::stod(fa[8]), -0.05);
  // Unknown covariance: empty sigma fields; a known one: its square roots.
  for (int k = 9; k < 16; ++k) {
    EXPECT_EQ(fa[k], "") << k;
    EXPECT_NEAR(std::stod(fb[k]), 0.002, 1e-15) << k;
  }
  EXPECT_EQ(fa[16] + fa[17], "10");  // extrinsic held, td not
  EXPECT_EQ(fb[16] + fb[17], "11");
  // Against the truth: 3 mm, no rotation, 10 ms; then 3 mm, 0.01 rad, 10 ms.
  EXPECT_NEAR(std::stod(fa[18]), 0.003, 1e-12);
  EXPECT_NEAR(std::stod(fa[19]), 0.0, 1e-12);
  EXPECT_NEAR(std::stod(fa[20]), 0.01, 1e-12);
  EXPECT_NEAR(std::stod(fb[19]), 0.01, 1e-12);

  // The plot beside it: written with the truth, refused without.
  const std::filesystem::path png = csv.string() + ".png";
  WriteCameraCalibrationPlot(d, "example", {a, b}, png.string());
  EXPECT_GT(std::filesystem::file_size(png), 1000u);
  std::filesystem::remove(png);
  d.truth.calibration.reset();
  EXPECT_THROW(WriteCameraCalibrationPlot(d, "example", {a, b}, png.string()), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(png));
}

}  // namespace
}  // namespace freedog

namespace freedog {
namespace {

// The boundary (datasets/robot_order.h): a recording whose columns are in another order gives
// the same estimate as the robot-ordered one, bit for bit, and an estimator handed columns
// out of order refuses them instead of misreading them.
TEST(BenchmarkRunTest, ColumnsInAnotherOrderGiveTheSameEstimate) {
  const RobotModel robot = RobotModel::LittleDog();
  const Dataset ordered = Example(2.0, 7);
  Dataset reversed = ordered;
  std::reverse(reversed.joint_names.begin(), reversed.joint_names.end());
  for (JointSample& s : reversed.joints) {
    s.q.reverseInPlace();
    s.dq.reverseInPlace();
    s.tau.reverseInPlace();
  }
  std::reverse(reversed.foot_names.begin(), reversed.foot_names.end());
  for (FootForceSample& f : reversed.feet) f.force.reverseInPlace();
  for (ContactSample& c : reversed.truth.contacts) {
    std::reverse(c.contact.begin(), c.contact.end());
    c.slip_m.reverseInPlace();
  }
  // The fused window's solver stops at a wall-clock budget, which makes two runs differ on a
  // loaded machine: unbounded here, so that only the column order could make them differ.
  const std::map<std::string, OptionSettings> settings = {
      {"naive", {}}, {"fused_leg_imu", {SettingFromText("window.max_solver_time_s=1e9")}}};
  for (const auto& [name, options] : settings) {
    const BenchmarkRun a = RunBenchmark(ordered, "a", robot, name, *MakeEstimator(name, options));
    const BenchmarkRun b = RunBenchmark(reversed, "b", robot, name, *MakeEstimator(name, options));
    ASSERT_EQ(a.trajectory.size(), b.trajectory.size()) << name;
    ASSERT_FALSE(a.trajectory.empty()) << name;
    for (size_t i = 0; i < a.trajectory.size(); ++i) {
      ASSERT_EQ(a.trajectory[i].p, b.trajectory[i].p) << name << " pose " << i;
    }
  }
  EstimatorSetup setup;
  setup.robot = &robot;
  setup.joint_names = reversed.joint_names;
  EXPECT_THROW(MakeEstimator("naive")->Initialize(setup), std::invalid_argument);
  EXPECT_THROW(MakeEstimator("fused_leg_imu")->Initialize(setup), std::invalid_argument);
}

// ScoreSlips matches a decision to the stance of its foot that contains it (or ended at most
// late_s before it) and counts per stance: here 2 of 3 decisions fall in slipping stances,
// one in a stance that did not slip, and 2 of the 3 slip events are found.
TEST(ScoreSlips, PerStancePrecisionAndRecall) {
  const std::vector<std::string> feet = {"fl", "fr", "hl", "hr"};
  auto stance = [](const std::string& foot, double t0, double t1, bool slip) {
    StanceSample s;
    s.foot = foot;
    s.t_start_ns = static_cast<int64_t>(t0 * 1e9);
    s.t_end_ns = static_cast<int64_t>(t1 * 1e9);
    s.slip = slip;
    return s;
  };
  const std::vector<StanceSample> stances = {stance("fl", 0.0, 1.0, true), stance("fr", 0.0, 1.0, false),
                                             stance("fl", 2.0, 3.0, true), stance("hl", 0.0, 1.0, true)};
  const std::vector<SlipDecision> decisions = {
      {static_cast<int64_t>(0.5e9), 0},   // fl, first stance: a slip
      {static_cast<int64_t>(0.6e9), 0},   // the same stance again: not a second event
      {static_cast<int64_t>(1.05e9), 2},  // hl, 50 ms after its slipping stance ended
      {static_cast<int64_t>(0.5e9), 1}};  // fr: its stance did not slip
  const SlipScore score = ScoreSlips(decisions, feet, stances, 0.1);
  EXPECT_EQ(score.events, 3u);
  EXPECT_EQ(score.decisions, 4u);
  EXPECT_DOUBLE_EQ(score.precision, 3.0 / 4.0);
  EXPECT_DOUBLE_EQ(score.recall, 2.0 / 3.0);
  // A decision later than late_s after the stance matches nothing and counts against
  // precision; no decisions leave precision undefined; no truth stances score nothing.
  EXPECT_DOUBLE_EQ(ScoreSlips({{static_cast<int64_t>(1.5e9), 2}}, feet, stances, 0.1).precision, 0.0);
  const SlipScore none = ScoreSlips({}, feet, stances);
  EXPECT_TRUE(std::isnan(none.precision));
  EXPECT_DOUBLE_EQ(none.recall, 0.0);
  EXPECT_EQ(ScoreSlips(decisions, feet, {}).events, 0u);
  EXPECT_TRUE(std::isnan(ScoreSlips(decisions, feet, {}).recall));
}

}  // namespace
}  // namespace freedog
