#include "datasets/sim/terrain.h"

#include <cmath>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "datasets/sim/mujoco_robot.h"
#include "datasets/sim/simulation.h"
#include "kinematics/robot_model.h"

namespace freedog {
namespace {

// The straight walk's foot tracks and foothold range, as RunSimulation lays them out.
struct Walk {
  std::vector<double> tracks_y;
  double start_x = 0.0;
  std::vector<Eigen::Vector2d> footholds;  // the nominal 40-step crawl's, 8 cm steps
};

Walk NominalWalk() {
  Walk w;
  double front_x = 0.0;
  for (const Eigen::Vector3d& f : RobotModel::LittleDog().NominalStanceFeet()) {
    w.tracks_y.push_back(f.y());
    front_x = std::max(front_x, f.x());
    for (int k = 1; k <= 10; ++k) w.footholds.emplace_back(f.x() + 0.08 * k, f.y());
  }
  w.start_x = front_x + 0.03;
  return w;
}

// Height of the MuJoCo ground under (x, y), by a ray cast down from 10 cm above (the robot
// is moved out of the way first).
double MujocoGroundHeight(MujocoRobot& sim, const Eigen::Vector2d& p) {
  if (sim.BodyPosition().x() < 10.0) {
    sim.SetState(Eigen::Vector3d(20.0, 20.0, 1.0), Eigen::Quaterniond::Identity(),
                 Eigen::VectorXd::Zero(sim.robot().num_joints()));
  }
  const mjtNum from[3] = {p.x(), p.y(), 0.1};
  const mjtNum down[3] = {0.0, 0.0, -1.0};
  int geom = -1;
  const mjtByte groups[6] = {1, 1, 1, 1, 1, 1};
  const double d = mj_ray(sim.model(), sim.data(), from, down, groups, 1, -1, &geom);
  return 0.1 - d;
}

TEST(Terrain, SlipperyMatsCoverAboutAThirdOfTheFootholds) {
  // Issue target: mats under about a third of the 40-step path's footholds. The lengths and
  // gaps are drawn per seed; over 20 seeds the mean share is a third within 0.05 and no
  // seed leaves fewer than one foothold in eight on a mat.
  const Walk walk = NominalWalk();
  double sum = 0.0;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    TerrainOptions options;
    options.kind = "slippery";
    const Terrain terrain(options, walk.tracks_y, walk.start_x, walk.start_x + 2.0, seed);
    const double coverage = terrain.MatCoverage(walk.footholds);
    EXPECT_GT(coverage, 0.125) << "seed " << seed;
    sum += coverage;
    for (const SlipperyMat& m : terrain.mats()) {
      EXPECT_DOUBLE_EQ(m.friction, 0.15);
      EXPECT_GE(m.centre.x() - m.half_size.x(), walk.start_x - 1e-12);  // the start is grippy
    }
  }
  EXPECT_NEAR(sum / 20.0, 1.0 / 3.0, 0.05);
}

TEST(Terrain, IsDeterministicPerSeed) {
  const Walk walk = NominalWalk();
  TerrainOptions options;
  options.kind = "slippery";
  const Terrain a(options, walk.tracks_y, walk.start_x, walk.start_x + 2.0, 3);
  const Terrain b(options, walk.tracks_y, walk.start_x, walk.start_x + 2.0, 3);
  const Terrain c(options, walk.tracks_y, walk.start_x, walk.start_x + 2.0, 4);
  ASSERT_EQ(a.mats().size(), b.mats().size());
  for (size_t i = 0; i < a.mats().size(); ++i) EXPECT_EQ(a.mats()[i].centre, b.mats()[i].centre);
  EXPECT_NE(a.mats()[0].centre, c.mats()[0].centre);
}

TEST(Terrain, MujocoMatsAreWhereTheTerrainSaysWithTheirFriction) {
  const Walk walk = NominalWalk();
  TerrainOptions options;
  options.kind = "slippery";
  const Terrain terrain(options, walk.tracks_y, walk.start_x, walk.start_x + 2.0, 0);
  MujocoRobot sim(RobotModel::LittleDog(), MjcfOptions(), &terrain);
  ASSERT_FALSE(terrain.mats().empty());
  const SlipperyMat& mat = terrain.mats()[0];
  EXPECT_NEAR(MujocoGroundHeight(sim, mat.centre), options.slippery_thickness_m, 1e-9);
  EXPECT_NEAR(MujocoGroundHeight(sim, mat.centre + Eigen::Vector2d(mat.half_size.x() + 0.01, 0.0)), 0.0,
              1e-9);
  const int geom = mj_name2id(sim.model(), mjOBJ_GEOM, "slippery_0");
  ASSERT_GE(geom, 0);
  EXPECT_DOUBLE_EQ(sim.model()->geom_friction[3 * geom], 0.15);
  // Priority above the feet's, so the mat's friction decides a foot's contact.
  EXPECT_GT(sim.model()->geom_priority[geom], 0);
}

TEST(Terrain, RoughHeightFieldInMujocoMatchesTheTerrain) {
  const Walk walk = NominalWalk();
  TerrainOptions options;
  options.kind = "rough";
  const Terrain terrain(options, walk.tracks_y, walk.start_x, walk.start_x + 2.0, 1);
  MujocoRobot sim(RobotModel::LittleDog(), MjcfOptions(), &terrain);
  double max_h = 0.0;
  for (double x = -0.3013; x <= 1.2; x += 0.037) {  // off the 1 cm grid lines, where mj_ray misses
    for (double y = -0.2; y <= 0.2; y += 0.041) {
      const Eigen::Vector2d p(x, y);
      const double h = terrain.Height(p);
      EXPECT_LE(std::abs(h), options.rough_amplitude_m + 1e-12);
      max_h = std::max(max_h, std::abs(h));
      // MuJoCo interpolates the 1 cm samples linearly over triangles, which misses the bumps'
      // curvature by up to 0.95 mm; the samples centre that error (terrain.cc), 0.68 mm at
      // most by ray casts every 1.4 mm on seeds 0-2, plus float rounding of the samples.
      EXPECT_NEAR(MujocoGroundHeight(sim, p), h, 0.8e-3) << x << " " << y;
    }
  }
  // Bumps of about the stated height (three waves rarely all peak together).
  EXPECT_GT(max_h, 0.6 * options.rough_amplitude_m);
  // The gradient is the height's derivative (central differences, 1e-6 m).
  const Eigen::Vector2d p(0.31, -0.07), dx(1e-6, 0.0), dy(0.0, 1e-6);
  const Eigen::Vector2d g = terrain.Gradient(p);
  EXPECT_NEAR(g.x(), (terrain.Height(p + dx) - terrain.Height(p - dx)) / 2e-6, 1e-6);
  EXPECT_NEAR(g.y(), (terrain.Height(p + dy) - terrain.Height(p - dy)) / 2e-6, 1e-6);
}

// walk_slippery: the mats under a third of the footholds make loaded feet slide. Issue
// target: >= 5 slip events per run (stances whose loaded contact point slides > 2 mm);
// measured 18-30 on seeds 0-4, against 1-20 on walk_straight's varied robots and none on
// the trot. The robot keeps walking.
TEST(Terrain, SlipperyWalkRecordsSlipEvents) {
  const SimResult r = RunSimulation(RobotModel::LittleDog(), ScenarioPreset("walk_slippery"), 0);
  EXPECT_EQ(r.summary.steps_completed, 40);
  EXPECT_FALSE(r.summary.body_touched_ground);
  EXPECT_GE(r.summary.slip_events, 5);
  int slips = 0;
  for (const StanceSample& s : r.dataset.truth.stances) slips += s.slip;
  EXPECT_EQ(slips, r.summary.slip_events);
}

}  // namespace
}  // namespace freedog
