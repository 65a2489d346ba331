#include <cmath>
#include <iostream>

#include <gtest/gtest.h>

#include "datasets/sim/simulation.h"
#include "kinematics/robot_model.h"

namespace freedog {
namespace {

// A short walk_rough: 12 crawl steps (3 gait cycles of 8 cm) over the +-1.5 cm, 10 cm
// wavelength bumps, the steps replanned from the measured feet. About 4 s each in Release.
SimSummary RoughWalk(uint64_t seed, bool measured_feet = true) {
  SimScenarioOptions options = ScenarioPreset("walk_rough");
  options.gait.steps = 12;
  options.gait.measured_feet = measured_feet;
  const SimSummary s = RunSimulation(RobotModel::LittleDog(), options, seed).summary;
  std::cout << "seed " << seed << ": " << s.BriefReport() << "\n";
  return s;
}

TEST(SimWalkRough, TwelveStepsOverTheBumpsWithoutFalling) {
  for (uint64_t seed : {0, 1}) {
    const SimSummary s = RoughWalk(seed);
    EXPECT_EQ(s.steps_completed, 12) << seed;
    EXPECT_FALSE(s.body_touched_ground) << seed;
    // The body goes lower where a foot in a trough would be out of reach.
    EXPECT_EQ(s.ik_failures, 0) << seed;
    // Three cycles of 8 cm: 0.24 m (measured 0.246 and 0.240 m); the feet's drift from their
    // footholds is corrected each step, so the distance is the planned one within 3 cm.
    EXPECT_NEAR(s.distance_m, 0.24, 0.03) << seed;
    // The heading controller holds the line (measured -1 and 13 mm).
    EXPECT_LT(std::abs(s.lateral_drift_m), 0.03) << seed;
    // The body stays nearly level: 0.069 and 0.046 rad at most measured on seeds 0 and 1
    // (open loop, the stance legs on the wrong ground heights tilt it by 0.082 and 0.123 rad
    // in these 12 steps, and further until it falls in 40).
    EXPECT_LT(s.max_tilt_rad, 0.09) << seed;
  }
}

}  // namespace
}  // namespace freedog
