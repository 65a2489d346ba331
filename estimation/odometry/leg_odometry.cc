#include "estimation/odometry/leg_odometry.h"

namespace freedog {

const char* LegOdometryStatusName(LegOdometryStatus status) {
  switch (status) {
    case LegOdometryStatus::kOk:
      return "ok";
    case LegOdometryStatus::kNotInitialized:
      return "not_initialized";
    case LegOdometryStatus::kBadJoints:
      return "bad_joints";
    case LegOdometryStatus::kBadTimestamp:
      return "bad_timestamp";
    case LegOdometryStatus::kBadOrientation:
      return "bad_orientation";
    case LegOdometryStatus::kTooFewStanceFeet:
      return "too_few_stance_feet";
    case LegOdometryStatus::kDegenerate:
      return "degenerate";
  }
  return "unknown";
}

}  // namespace freedog
