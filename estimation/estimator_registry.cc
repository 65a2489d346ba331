#include "estimation/estimator_registry.h"

#include <stdexcept>

#include "estimation/fused_leg_imu_estimator.h"
#include "estimation/odometry/leg_odometry_estimator.h"
#include "estimation/odometry/kinodynamic_odometry.h"
#include "estimation/odometry/naive_odometry.h"
#include "estimation/odometry/rolling_contact_odometry.h"

namespace freedog {
namespace {

using Orientation = LegOdometryEstimatorOptions::Orientation;

EstimatorInfo LegOdometryEntry(std::string name, std::string description, Orientation orientation,
                               LegOdometryEstimator::ModelFactory factory, bool compensate_backlash = false) {
  return {std::move(name), std::move(description), [orientation, factory, compensate_backlash]() {
            LegOdometryEstimatorOptions options;
            options.orientation = orientation;
            options.compensate_backlash = compensate_backlash;
            return std::make_unique<LegOdometryEstimator>(factory, options);
          }};
}

std::unique_ptr<LegOdometry> MakeKinodynamic(const RobotModel& robot,
                                             KinodynamicOdometryOptions::Integrator integrator) {
  KinodynamicOdometryOptions options;
  options.integrator = integrator;
  return std::make_unique<KinodynamicOdometry>(robot, options);
}

}  // namespace

const std::vector<EstimatorInfo>& BuiltinEstimators() {
  static const std::vector<EstimatorInfo> estimators = {
      LegOdometryEntry("naive", "§4.1 odometry I: stance feet fixed, rigid registration of >= 3 feet",
                       Orientation::kNone,
                       [](const RobotModel& robot) { return std::make_unique<NaiveOdometry>(robot); }),
      LegOdometryEntry(
          "rolling", "§4.2 odometry II: rolling spherical feet, orientation from the IMU's estimate",
          Orientation::kImu,
          [](const RobotModel& robot) { return std::make_unique<RollingContactOdometry>(robot); }),
      LegOdometryEntry(
          "rolling_bc", "§4.2 odometry II on backlash-compensated encoders (flank from the joint torques)",
          Orientation::kImu,
          [](const RobotModel& robot) { return std::make_unique<RollingContactOdometry>(robot); }, true),
      LegOdometryEntry(
          "rolling_mocap", "§4.2 odometry II with the mocap orientation (the thesis's comparison)",
          Orientation::kMocap,
          [](const RobotModel& robot) { return std::make_unique<RollingContactOdometry>(robot); }),
      LegOdometryEntry("kinodynamic_euler",
                       "§4.3 odometry III: closed-chain kinodynamic model, Euler steps as the thesis",
                       Orientation::kNone,
                       [](const RobotModel& robot) {
                         return MakeKinodynamic(robot, KinodynamicOdometryOptions::Integrator::kEuler);
                       }),
      LegOdometryEntry("kinodynamic",
                       "§4.3 odometry III with the on-manifold midpoint integrator",
                       Orientation::kNone,
                       [](const RobotModel& robot) {
                         return MakeKinodynamic(robot, KinodynamicOdometryOptions::Integrator::kMidpoint);
                       }),
      {"fused_leg_imu",
       "IMU preintegration and leg kinematics in a sliding-window factor graph (Ceres), marginalised",
       []() { return std::make_unique<FusedLegImuEstimator>(); }},
      {"batch_leg_imu", "the same factors smoothed over the whole run (the window's accuracy reference)",
       []() {
         FusedLegImuOptions options;
         options.batch = true;
         return std::make_unique<FusedLegImuEstimator>(options);
       }},
  };
  return estimators;
}

std::vector<std::string> EstimatorNames() {
  std::vector<std::string> names;
  for (const EstimatorInfo& e : BuiltinEstimators()) names.push_back(e.name);
  return names;
}

std::unique_ptr<Estimator> MakeEstimator(const std::string& name) {
  for (const EstimatorInfo& e : BuiltinEstimators()) {
    if (e.name == name) return e.make();
  }
  std::string known;
  for (const std::string& n : EstimatorNames()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown estimator '" + name + "' (known: " + known + ")");
}

}  // namespace freedog
