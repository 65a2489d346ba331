// freedog-inspect: look at what freedog reads before running anything on it.
//
//   freedog-inspect robot [--urdf FILE]          legs, joints, limits, nominal stance
//   freedog-inspect dataset DIR                  validate a dataset and summarise it
//   freedog-inspect example --out DIR [--seconds S] [--seed N] [--force]
//                                                write an example dataset, read it back and
//                                                check the round trip is lossless
//
// Exit status: 0 on success, 1 on bad input (the message names file, line and field).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>

#include <CLI/CLI.hpp>

#include "datasets/dataset.h"
#include "datasets/dataset_compare.h"
#include "datasets/example_dataset.h"
#include "kinematics/leg_kinematics.h"
#include "kinematics/robot_model.h"

namespace fs = std::filesystem;
using namespace freedog;

namespace {

void PrintRobot(const RobotModel& robot) {
  std::printf("robot %s (%s)\n", robot.name().c_str(), robot.source().c_str());
  std::printf("  legs %d, joints %d, total mass %.4f kg\n", robot.num_legs(), robot.num_joints(),
              robot.total_mass());
  std::printf("\n  %-6s %-8s %-24s %-10s %-10s %-26s\n", "leg", "joint", "origin in parent [m]", "lower",
              "upper", "axis");
  for (const LegModel& leg : robot.legs()) {
    for (const JointModel& joint : leg.joints) {
      const Eigen::Vector3d& t = joint.T_parent_joint.t;
      std::printf("  %-6s %-8s (%7.4f %7.4f %7.4f) %+9.4f  %+9.4f  (%g %g %g)\n", leg.name.c_str(),
                  joint.name.c_str(), t.x(), t.y(), t.z(), joint.lower, joint.upper, joint.axis.x(),
                  joint.axis.y(), joint.axis.z());
    }
    const Eigen::Vector3d& f = leg.T_lower_foot.t;
    std::printf("  %-6s %-8s (%7.4f %7.4f %7.4f)  foot sphere r = %.4f m\n", leg.name.c_str(), "foot", f.x(),
                f.y(), f.z(), leg.foot_radius);
  }

  const Eigen::VectorXd q = robot.NominalStanceJoints();
  const std::vector<Eigen::Vector3d> feet = FootPositions(robot, q);
  std::printf("\n  nominal stance (foot centres %.3f m below the body origin)\n",
              RobotModel::kNominalFootDepth);
  std::printf("  %-6s %-30s %-28s\n", "leg", "q hx hy k [rad]", "p_b_f [m]");
  for (int l = 0; l < robot.num_legs(); ++l) {
    const int j = robot.leg(l).first_joint_index;
    std::printf("  %-6s (%+7.4f %+7.4f %+7.4f)      (%+7.4f %+7.4f %+7.4f)\n", robot.leg(l).name.c_str(),
                q[j], q[j + 1], q[j + 2], feet[l].x(), feet[l].y(), feet[l].z());
  }
  if (robot.has_camera()) {
    const Rigid3d T_b_c = robot.T_b_c();
    std::printf("\n  camera T_b_c: p_b_c = (%.4f %.4f %.4f) m, q_b_c (w x y z) = (%.4f %.4f %.4f %.4f)\n",
                T_b_c.t.x(), T_b_c.t.y(), T_b_c.t.z(), T_b_c.q.w(), T_b_c.q.x(), T_b_c.q.y(), T_b_c.q.z());
  }
}

double DurationSeconds(int64_t first_ns, int64_t last_ns) { return 1e-9 * (last_ns - first_ns); }

template <typename Samples>
void PrintStream(const char* name, const Samples& samples) {
  if (samples.empty()) {
    std::printf("  %-16s absent\n", name);
    return;
  }
  const double span = DurationSeconds(samples.front().t_ns, samples.back().t_ns);
  const double rate = span > 0 ? (samples.size() - 1) / span : 0.0;
  std::printf("  %-16s %8zu samples  %9.3f .. %9.3f s  %7.1f Hz\n", name, samples.size(),
              1e-9 * samples.front().t_ns, 1e-9 * samples.back().t_ns, rate);
}

void PrintDataset(const std::string& dir, const Dataset& d) {
  std::printf("dataset %s\n", dir.c_str());
  std::printf("  format %s version %d, robot %s, scenario %s, seed %llu\n", d.info.format.c_str(),
              d.info.version, d.info.robot.c_str(), d.info.scenario.empty() ? "-" : d.info.scenario.c_str(),
              static_cast<unsigned long long>(d.info.seed));
  std::printf("  joints (%zu):", d.joint_names.size());
  for (const auto& n : d.joint_names) std::printf(" %s", n.c_str());
  std::printf("\n  feet (%zu):", d.foot_names.size());
  for (const auto& n : d.foot_names) std::printf(" %s", n.c_str());
  std::printf("\n");
  PrintStream("joints.csv", d.joints);
  PrintStream("imu.csv", d.imu);
  PrintStream("feet.csv", d.feet);
  // Rates per tracked object: one mocap frame carries a row for each object.
  std::map<std::string, std::vector<MocapSample>> mocap_objects;
  for (const MocapSample& m : d.mocap) mocap_objects[m.object].push_back(m);
  if (mocap_objects.empty()) PrintStream("mocap.csv", d.mocap);
  for (const auto& [object, samples] : mocap_objects) {
    PrintStream(("mocap " + object).c_str(), samples);
  }
  PrintStream("cam0/frames.csv", d.frames);
  if (d.calibration.camera) {
    const CameraIntrinsics& c = *d.calibration.camera;
    std::printf("  camera %dx%d fx %.2f fy %.2f cx %.2f cy %.2f, td %.4f s\n", c.image_width, c.image_height,
                c.fx, c.fy, c.cx, c.cy, d.calibration.td_s.value_or(0.0));
  }
  PrintStream("truth/body.csv", d.truth.body);
  PrintStream("truth/contacts", d.truth.contacts);
}

int RunExample(const std::string& out, double seconds, uint64_t seed, bool force) {
  const RobotModel robot = RobotModel::LittleDog();
  const Dataset made = MakeExampleDataset(robot.joint_names(), robot.foot_names(), seconds, seed);
  WriteOptions write_options;
  write_options.overwrite = force;
  WriteDataset(made, out, write_options);
  std::printf("wrote %s\n", out.c_str());

  const Dataset read = ReadDataset(out);
  const std::vector<std::string> differences = CompareDatasets(made, read);
  size_t values = 0;
  for (const auto& s : read.joints) values += 1 + s.q.size() + s.dq.size() + s.tau.size();
  values += read.imu.size() * 11 + read.mocap.size() * 8 + read.truth.body.size() * 14;
  for (const auto& s : read.feet) values += 1 + s.force.size();
  PrintDataset(out, read);
  if (!differences.empty()) {
    std::fprintf(stderr, "round trip NOT lossless:\n");
    for (const auto& line : differences) std::fprintf(stderr, "  %s\n", line.c_str());
    return 1;
  }
  std::printf("round trip: lossless (%zu numbers compared bit for bit)\n", values);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"freedog-inspect: print a robot model, validate a dataset, write an example"};
  app.require_subcommand(1);

  std::string urdf;
  CLI::App* robot_cmd = app.add_subcommand("robot", "print a robot model (default: LittleDog)");
  robot_cmd->add_option("--urdf", urdf, "URDF file to load instead of the shipped LittleDog")
      ->check(CLI::ExistingFile);

  std::string dataset_dir;
  CLI::App* dataset_cmd = app.add_subcommand("dataset", "validate a dataset folder and summarise it");
  dataset_cmd->add_option("dir", dataset_dir, "dataset folder")->required();

  std::string out;
  double seconds = 2.0;
  uint64_t seed = 0;
  bool force = false;
  CLI::App* example_cmd =
      app.add_subcommand("example", "write a small synthetic dataset, read it back, check the round trip");
  example_cmd->add_option("--out", out, "output folder (must be absent or empty)")->required();
  example_cmd->add_option("--seconds", seconds, "duration [s]")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 600.0));
  example_cmd->add_option("--seed", seed, "random seed")->capture_default_str();
  example_cmd->add_flag("--force", force, "replace a non-empty output folder");

  CLI11_PARSE(app, argc, argv);

  try {
    if (*robot_cmd) {
      PrintRobot(urdf.empty() ? RobotModel::LittleDog() : RobotModel::FromUrdfFile(urdf));
      return 0;
    }
    if (*dataset_cmd) {
      PrintDataset(dataset_dir, ReadDataset(dataset_dir));
      std::printf("valid\n");
      return 0;
    }
    if (*example_cmd) return RunExample(out, seconds, seed, force);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "freedog-inspect: %s\n", e.what());
    return 1;
  }
  return 0;
}
