// Helpers shared by the kinematics tests.
#ifndef FREEDOG_TESTS_KINEMATICS_KINEMATICS_TEST_UTIL_H_
#define FREEDOG_TESTS_KINEMATICS_KINEMATICS_TEST_UTIL_H_

#include <cstdio>
#include <random>
#include <string>

#include <Eigen/Core>

#include "kinematics/robot_model.h"

namespace freedog {
namespace testing_util {

// Figures recorded in the test XML (and printed) so that runs can be compared.
inline std::string Sci(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.3g", value);
  return buffer;
}

// A joint configuration drawn uniformly inside the leg's joint limits.
inline Eigen::Vector3d RandomInLimits(const LegModel& leg, std::mt19937& rng) {
  Eigen::Vector3d q;
  for (int i = 0; i < 3; ++i) {
    std::uniform_real_distribution<double> u(leg.joints[i].lower, leg.joints[i].upper);
    q(i) = u(rng);
  }
  return q;
}

}  // namespace testing_util
}  // namespace freedog

#endif  // FREEDOG_TESTS_KINEMATICS_KINEMATICS_TEST_UTIL_H_
