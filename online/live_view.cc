#include "online/live_view.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "kinematics/leg_kinematics.h"
#include "online/wire_eigen.h"

namespace freedog {
namespace {

enum Channel { kPose = 0, kTrajectory = 1, kFootholds = 2, kCovariance = 3 };

nlohmann::json Stamp(int64_t t_ns) { return {{"sec", t_ns / 1000000000}, {"nsec", t_ns % 1000000000}}; }
nlohmann::json Point(const Eigen::Vector3d& p) { return {{"x", p.x()}, {"y", p.y()}, {"z", p.z()}}; }
nlohmann::json Orientation(const Eigen::Quaterniond& q) {
  return {{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}};
}
Eigen::Vector3d Position(const wire::State& s) { return ToEigen(s.p_w_b()); }
Eigen::Quaterniond Rotation(const wire::State& s) { return ToEigen(s.q_w_b()); }
nlohmann::json Pose(const wire::State& s) {
  return {{"position", Point(Position(s))}, {"orientation", Orientation(Rotation(s))}};
}
nlohmann::json Entity(int64_t t_ns, const char* id, nlohmann::json spheres) {
  return {{"timestamp", Stamp(t_ns)},
          {"frame_id", "world"},
          {"id", id},
          {"lifetime", Stamp(0)},
          {"frame_locked", false},
          {"metadata", nlohmann::json::array()},
          {"arrows", nlohmann::json::array()},
          {"cubes", nlohmann::json::array()},
          {"spheres", std::move(spheres)},
          {"cylinders", nlohmann::json::array()},
          {"lines", nlohmann::json::array()},
          {"triangles", nlohmann::json::array()},
          {"texts", nlohmann::json::array()},
          {"models", nlohmann::json::array()}};
}

constexpr int64_t kTrajectoryPeriodNs = 500000000;   // sent at 2 Hz
constexpr int64_t kTrajectorySpacingNs = 100000000;  // a pose per 0.1 s
constexpr size_t kTrajectoryPoses = 600;
constexpr int64_t kFootholdsPeriodNs = 100000000;    // 10 Hz
constexpr int64_t kCovariancePeriodNs = 1000000000;  // 1 Hz

}  // namespace

LiveView::LiveView(uint16_t port, const RobotModel& robot)
    : server_(std::make_unique<FoxgloveServer>(
          port,
          std::vector<FoxgloveChannel>{{"/pose", "foxglove.PoseInFrame", FoxglovePoseInFrameSchema()},
                                       {"/trajectory", "foxglove.PosesInFrame", FoxglovePosesInFrameSchema()},
                                       {"/footholds", "foxglove.SceneUpdate", FoxgloveSceneUpdateSchema()},
                                       {"/covariance", "foxglove.SceneUpdate", FoxgloveSceneUpdateSchema()}},
          "freedog-estimator")),
      robot_(robot) {}

void LiveView::Publish(const wire::State& s, const JointSample* joints,
                       const std::optional<Eigen::Matrix<double, 6, 6>>& covariance) {
  const int64_t t = s.t_ns();
  server_->Publish(
      kPose, t, nlohmann::json({{"timestamp", Stamp(t)}, {"frame_id", "world"}, {"pose", Pose(s)}}).dump());
  if (t >= next_trajectory_pose_ns_) {
    trajectory_.emplace_back(t, s);
    if (trajectory_.size() > kTrajectoryPoses) trajectory_.pop_front();
    next_trajectory_pose_ns_ = t + kTrajectorySpacingNs;
  }
  if (t >= next_trajectory_ns_) {
    nlohmann::json poses = nlohmann::json::array();
    for (const auto& [tp, sp] : trajectory_) poses.push_back(Pose(sp));
    server_->Publish(
        kTrajectory, t,
        nlohmann::json({{"timestamp", Stamp(t)}, {"frame_id", "world"}, {"poses", poses}}).dump());
    next_trajectory_ns_ = t + kTrajectoryPeriodNs;
  }
  if (joints && t >= next_footholds_ns_ && joints->q.size() == robot_.num_joints()) {
    const std::vector<Eigen::Vector3d> feet = FootPositions<double>(robot_, joints->q);
    const Eigen::Quaterniond q = Rotation(s).normalized();
    nlohmann::json spheres = nlohmann::json::array();
    for (size_t k = 0; k < feet.size() && static_cast<int>(k) < s.contact_size(); ++k) {
      if (!s.contact(static_cast<int>(k))) continue;
      spheres.push_back({{"pose",
                          {{"position", Point(Position(s) + q * feet[k])},
                           {"orientation", Orientation(Eigen::Quaterniond::Identity())}}},
                         {"size", Point(Eigen::Vector3d::Constant(0.02))},
                         {"color", {{"r", 0.1}, {"g", 0.8}, {"b", 0.2}, {"a", 1.0}}}});
    }
    server_->Publish(kFootholds, t,
                     nlohmann::json({{"deletions", nlohmann::json::array()},
                                     {"entities", {Entity(t, "footholds", spheres)}}})
                         .dump());
    next_footholds_ns_ = t + kFootholdsPeriodNs;
  }
  if (covariance && CovarianceDue(t)) {
    // The position block is in W: its eigenvectors orient the ellipsoid, 3 sigma per axis.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(covariance->topLeftCorner<3, 3>());
    Eigen::Matrix3d R = eig.eigenvectors();
    if (R.determinant() < 0) R.col(2) *= -1.0;
    const Eigen::Vector3d size = 2.0 * 3.0 * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
    nlohmann::json ellipsoid = {
        {"pose", {{"position", Point(Position(s))}, {"orientation", Orientation(Eigen::Quaterniond(R))}}},
        {"size", Point(size)},
        {"color", {{"r", 0.9}, {"g", 0.5}, {"b", 0.1}, {"a", 0.4}}}};
    server_->Publish(
        kCovariance, t,
        nlohmann::json({{"deletions", nlohmann::json::array()},
                        {"entities", {Entity(t, "covariance", nlohmann::json::array({ellipsoid}))}}})
            .dump());
    next_covariance_ns_ = t + kCovariancePeriodNs;
  }
}

}  // namespace freedog
