#include "estimation/estimator_registry.h"

#include <stdexcept>

#include "estimation/fused_leg_imu_estimator.h"
#include "estimation/odometry/kinodynamic_odometry.h"
#include "estimation/odometry/leg_odometry_estimator.h"
#include "estimation/odometry/naive_odometry.h"
#include "estimation/odometry/rolling_contact_odometry.h"

namespace freedog {
namespace {

using Orientation = LegOdometryEstimatorOptions::Orientation;

// An entry whose options are `defaults` with the settings applied, made by `make`.
template <typename Options, typename Make>
EstimatorInfo Entry(std::string name, std::string description, Options defaults, Make make) {
  return {std::move(name), std::move(description),
          [defaults, make](const OptionSettings& settings) {
            Options options = defaults;
            ApplyOptions(settings, &options);
            ConfiguredEstimator configured;
            configured.options = OptionsToJson(options);
            configured.estimator = make(options);
            return configured;
          },
          [defaults]() { return OptionKeys(defaults); }};
}

// A leg-odometry model run by LegOdometryEstimator: the runner's options at the top level,
// the model's under "model".
template <typename ModelOptions>
struct OdometryEntryOptions {
  LegOdometryEstimatorOptions estimator;
  ModelOptions model;

  template <typename Visitor>
  void VisitFields(Visitor& v) {
    estimator.VisitFields(v);
    v.Group("model", model);
  }
};

template <typename Model, typename ModelOptions>
EstimatorInfo OdometryEntry(std::string name, std::string description, Orientation orientation,
                            ModelOptions model = {}, bool compensate_backlash = false) {
  OdometryEntryOptions<ModelOptions> defaults;
  defaults.estimator.orientation = orientation;
  defaults.estimator.compensate_backlash = compensate_backlash;
  defaults.model = model;
  return Entry(std::move(name), std::move(description), defaults,
               [](const OdometryEntryOptions<ModelOptions>& o) {
                 std::string error;
                 if (!o.model.IsValid(&error)) throw std::invalid_argument("model options: " + error);
                 const ModelOptions model_options = o.model;
                 return std::make_unique<LegOdometryEstimator>(
                     [model_options](const RobotModel& robot) {
                       return std::make_unique<Model>(robot, model_options);
                     },
                     o.estimator);
               });
}

KinodynamicOdometryOptions KinodynamicWith(KinodynamicOdometryOptions::Integrator integrator) {
  KinodynamicOdometryOptions options;
  options.integrator = integrator;
  return options;
}

std::unique_ptr<Estimator> MakeFused(const FusedLegImuOptions& options) {
  return std::make_unique<FusedLegImuEstimator>(options);
}

FusedLegImuOptions BatchDefaults() {
  FusedLegImuOptions options;
  options.batch = true;
  return options;
}

FusedLegImuOptions WithMarkers(FusedLegImuOptions options) {
  options.camera.enabled = true;
  return options;
}

EstimatorInfo NeedsMarkers(EstimatorInfo info) {
  info.needs_markers = true;
  return info;
}

}  // namespace

const std::vector<EstimatorInfo>& BuiltinEstimators() {
  using Integrator = KinodynamicOdometryOptions::Integrator;
  static const std::vector<EstimatorInfo> estimators = {
      OdometryEntry<NaiveOdometry, NaiveOdometryOptions>(
          "naive", "§4.1 odometry I: stance feet fixed, rigid registration of >= 3 feet", Orientation::kNone),
      OdometryEntry<RollingContactOdometry, RollingContactOdometryOptions>(
          "rolling", "§4.2 odometry II: rolling spherical feet, orientation from the IMU's estimate",
          Orientation::kImu),
      OdometryEntry<RollingContactOdometry, RollingContactOdometryOptions>(
          "rolling_bc", "§4.2 odometry II on backlash-compensated encoders (flank from the joint torques)",
          Orientation::kImu, {}, true),
      OdometryEntry<RollingContactOdometry, RollingContactOdometryOptions>(
          "rolling_mocap", "§4.2 odometry II with the mocap orientation (the thesis's comparison)",
          Orientation::kMocap),
      OdometryEntry<KinodynamicOdometry, KinodynamicOdometryOptions>(
          "kinodynamic_euler", "§4.3 odometry III: closed-chain kinodynamic model, Euler steps as the thesis",
          Orientation::kNone, KinodynamicWith(Integrator::kEuler)),
      OdometryEntry<KinodynamicOdometry, KinodynamicOdometryOptions>(
          "kinodynamic", "§4.3 odometry III with the on-manifold midpoint integrator", Orientation::kNone,
          KinodynamicWith(Integrator::kMidpoint)),
      Entry("fused_leg_imu",
            "IMU preintegration and leg kinematics in a sliding-window factor graph (Ceres), marginalised",
            FusedLegImuOptions(), MakeFused),
      Entry("batch_leg_imu", "the same factors smoothed over the whole run (the window's accuracy reference)",
            BatchDefaults(), MakeFused),
      NeedsMarkers(Entry("fused_leg_imu_markers",
                         "fused_leg_imu with the camera's marker observations, T_b_c and td estimated online "
                         "(needs markers.yaml)",
                         WithMarkers(FusedLegImuOptions()), MakeFused)),
      NeedsMarkers(Entry("batch_leg_imu_markers", "fused_leg_imu_markers smoothed over the whole run",
                         WithMarkers(BatchDefaults()), MakeFused)),
  };
  return estimators;
}

bool CanRun(const EstimatorInfo& info, const Dataset& dataset, std::string* why) {
  if (!info.needs_markers) return true;
  std::string missing;
  if (dataset.frames.empty())
    missing = "no camera frames";
  else if (!dataset.calibration.camera)
    missing = "no camera in calibration.yaml";
  else if (!dataset.markers)
    missing = "no markers.yaml";
  if (why) *why = missing;
  return missing.empty();
}

std::vector<std::string> EstimatorNames() {
  std::vector<std::string> names;
  for (const EstimatorInfo& e : BuiltinEstimators()) names.push_back(e.name);
  return names;
}

const EstimatorInfo& FindEstimator(const std::string& name) {
  for (const EstimatorInfo& e : BuiltinEstimators()) {
    if (e.name == name) return e;
  }
  std::string known;
  for (const std::string& n : EstimatorNames()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown estimator '" + name + "' (known: " + known + ")");
}

ConfiguredEstimator ConfigureEstimator(const std::string& name, const OptionSettings& settings) {
  return FindEstimator(name).make(settings);
}

std::unique_ptr<Estimator> MakeEstimator(const std::string& name, const OptionSettings& settings) {
  return ConfigureEstimator(name, settings).estimator;
}

}  // namespace freedog
