// What freedog-estimator shows Foxglove (foxglove_server.h): the body pose at every state
// (/pose, foxglove.PoseInFrame), the trajectory so far (/trajectory, foxglove.PosesInFrame,
// a pose per 0.1 s of robot time, the last 600, sent at 2 Hz), the stance feet (/footholds,
// foxglove.SceneUpdate: a sphere per foot in contact, from the joint angles through the
// robot's kinematics and the estimated pose, at 10 Hz) and the pose's position covariance
// (/covariance, foxglove.SceneUpdate: the 3-sigma ellipsoid, whenever the estimator computed
// the covariance, 1 Hz at most), all in frame "world".
#ifndef FREEDOG_ONLINE_LIVE_VIEW_H_
#define FREEDOG_ONLINE_LIVE_VIEW_H_

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>

#include <Eigen/Core>

#include "datasets/measurements.h"
#include "freedog.pb.h"
#include "kinematics/robot_model.h"
#include "online/foxglove_server.h"

namespace freedog {

class LiveView {
 public:
  // Serves on 127.0.0.1:port (0: a free one). Throws std::runtime_error when it cannot.
  LiveView(uint16_t port, const RobotModel& robot);
  uint16_t port() const { return server_->port(); }
  const FoxgloveServer& server() const { return *server_; }

  // After each state: its joints (nullptr when none yet) and, when the estimator computed
  // one for this state, the 6x6 [dp (W); dphi (B)] covariance of the pose (shown at 1 Hz at
  // most).
  void Publish(const wire::State& state, const JointSample* joints,
               const std::optional<Eigen::Matrix<double, 6, 6>>& covariance);

 private:
  bool CovarianceDue(int64_t t_ns) const { return t_ns >= next_covariance_ns_; }
  std::unique_ptr<FoxgloveServer> server_;
  const RobotModel& robot_;
  std::deque<std::pair<int64_t, wire::State>> trajectory_;
  int64_t next_trajectory_ns_ = INT64_MIN, next_footholds_ns_ = INT64_MIN, next_covariance_ns_ = INT64_MIN;
  int64_t next_trajectory_pose_ns_ = INT64_MIN;
};

}  // namespace freedog

#endif  // FREEDOG_ONLINE_LIVE_VIEW_H_
