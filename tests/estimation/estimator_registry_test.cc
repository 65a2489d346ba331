#include "estimation/estimator_registry.h"

#include <string>

#include <gtest/gtest.h>

namespace freedog {
namespace {

TEST(EstimatorRegistry, EveryEstimatorRecordsItsOptionsAndIsRemadeFromTheRecord) {
  for (const std::string& name : EstimatorNames()) {
    const ConfiguredEstimator configured = ConfigureEstimator(name);
    ASSERT_TRUE(configured.estimator) << name;
    ASSERT_TRUE(configured.options.is_object()) << name;
    EXPECT_EQ(configured.options.size() > 0, true) << name;
    // The record read back as settings reproduces the same options: the record is complete
    // enough to re-run a result from it.
    const OptionSettings settings = SettingsFromYaml(YAML::Load(configured.options.dump()), name);
    EXPECT_EQ(ConfigureEstimator(name, settings).options, configured.options) << name;
    EXPECT_EQ(FindEstimator(name).keys().size(), settings.size()) << name;
  }
}

TEST(EstimatorRegistry, EntriesKeepTheirDefiningChoices) {
  EXPECT_EQ(ConfigureEstimator("naive").options["orientation"], "none");
  EXPECT_EQ(ConfigureEstimator("rolling").options["orientation"], "imu");
  EXPECT_EQ(ConfigureEstimator("rolling_mocap").options["orientation"], "mocap");
  EXPECT_EQ(ConfigureEstimator("rolling_bc").options["compensate_backlash"], true);
  EXPECT_EQ(ConfigureEstimator("kinodynamic_euler").options["model"]["integrator"], "euler");
  EXPECT_EQ(ConfigureEstimator("kinodynamic").options["model"]["integrator"], "midpoint");
  EXPECT_EQ(ConfigureEstimator("fused_leg_imu").options["batch"], false);
  EXPECT_EQ(ConfigureEstimator("batch_leg_imu").options["batch"], true);
  EXPECT_EQ(ConfigureEstimator("fused_leg_imu_markers").options["camera"]["enabled"], true);
  EXPECT_EQ(ConfigureEstimator("batch_leg_imu_markers").options["batch"], true);
  EXPECT_EQ(ConfigureEstimator("fused_leg_imu").options["camera"]["enabled"], false);
}

TEST(EstimatorRegistry, MarkerEstimatorsRunOnlyWhereTheCameraAndMarkersAre) {
  Dataset d;
  std::string why;
  EXPECT_TRUE(CanRun(FindEstimator("fused_leg_imu"), d, &why));
  EXPECT_FALSE(CanRun(FindEstimator("fused_leg_imu_markers"), d, &why));
  EXPECT_EQ(why, "no camera frames");
  d.frames.push_back(CameraFrame{1, "000000.png", std::nullopt});
  d.calibration.camera = CameraIntrinsics();
  EXPECT_FALSE(CanRun(FindEstimator("batch_leg_imu_markers"), d, &why));
  EXPECT_EQ(why, "no markers.yaml");
  d.markers = MarkerMap();
  EXPECT_TRUE(CanRun(FindEstimator("fused_leg_imu_markers"), d, &why));
}

TEST(EstimatorRegistry, SettingsReachTheEstimatorAndBadOnesAreRejected) {
  const OptionSettings settings = {SettingFromText("window.window_nodes=4"),
                                   SettingFromText("rolling_correction=false")};
  const ConfiguredEstimator c = ConfigureEstimator("fused_leg_imu", settings);
  EXPECT_EQ(c.options["window"]["window_nodes"], 4);
  EXPECT_EQ(c.options["rolling_correction"], false);  // the default is true
  EXPECT_THROW(ConfigureEstimator("fused_leg_imu", {SettingFromText("window.nodes=4")}), OptionsError);
  // Values the options' IsValid refuses are refused when the estimator is made.
  EXPECT_THROW(ConfigureEstimator("fused_leg_imu", {SettingFromText("node_period_s=-1")}),
               std::invalid_argument);
  EXPECT_THROW(ConfigureEstimator("kinodynamic", {SettingFromText("model.integrator=rk4")}), OptionsError);
  EXPECT_THROW(FindEstimator("no_such_estimator"), std::invalid_argument);
}

}  // namespace
}  // namespace freedog
