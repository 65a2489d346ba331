// freedog-sim: generate a dataset from a named scenario (MuJoCo physics, sensor models,
// rendered camera).
//
//   freedog-sim SCENARIO --out DIR [--seed N] [--camera none|usb|firewire] [--set key=value ...] [--force]
//   freedog-sim --list [SCENARIO]        scenarios, and every --set key with its value
//
// Scenarios: walk_straight (the thesis §4.4 trial: 40 crawl steps of 8 cm, ~55 s),
// trot_straight (a 0.8 m trot), sway (body swayed side to side on planted feet, §5.2.3),
// sway_latency (the sway in front of a chessboard, USB camera), wiggle (six-axis body motion
// for IMU / extrinsic calibration), wiggle_extrinsic (the wiggle in front of a mocap-tracked
// chessboard rig, §5.2.2), stand (standing still), chessboard_intrinsics (chessboard stills,
// §5.2.2), marker_boxes (boxes with coloured-band markers from varied poses and lighting,
// §5.4.2), planar_obstacles (crawl into a field of coloured no-step patches, §5.3),
// line_course (trot steered along a painted line, §3.3), marker_walk (trot round a closed
// course past boxes with coloured-band markers, with the marker maps).
//
// --camera loads a camera preset over the scenario's (before any --set, so camera.* keys
// edit it). Rendered images go to a temporary folder next to DIR while the run lasts.
//
// The dataset is written atomically (nothing is left behind on failure). A non-empty DIR is
// refused unless --force. Bad options are reported before anything is simulated or written.
// Progress and the run's summary go to stderr.
//
// Exit status: 0 on success, 1 on bad input or failure.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <unistd.h>

#include <glog/logging.h>
#include <CLI/CLI.hpp>

#include "datasets/dataset.h"
#include "datasets/sim/simulation.h"
#include "kinematics/robot_model.h"

namespace fs = std::filesystem;
using namespace freedog;

namespace {

void PrintList(const SimScenarioOptions& options) {
  std::printf("scenarios:\n");
  for (const std::string& name : ScenarioNames()) std::printf("  %s\n", name.c_str());
  std::printf("\noptions of %s (--set key=value):\n", options.scenario.c_str());
  for (const ScenarioOptionKey& key : ScenarioOptionKeys(options)) {
    std::printf("  %-36s %-12s %s\n", key.key.c_str(), key.value.c_str(), key.help.c_str());
  }
}

bool IsNonEmptyDirectory(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return false;
  if (!fs::is_directory(dir, ec)) return true;  // a file in the way counts as occupied
  return fs::directory_iterator(dir, ec) != fs::directory_iterator();
}

}  // namespace

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  FLAGS_logtostderr = true;
  FLAGS_minloglevel = google::GLOG_WARNING;

  CLI::App app{"freedog-sim: simulate the LittleDog in MuJoCo and write a freedog dataset"};
  std::string scenario;
  std::string out;
  uint64_t seed = 0;
  std::string camera;
  std::vector<std::string> sets;
  std::string config_file;
  bool list = false;
  bool force = false;
  bool quiet = false;
  std::string urdf;
  app.add_option("scenario", scenario, "scenario name (--list shows them)");
  app.add_option("--out,-o", out, "output dataset folder");
  app.add_option("--seed", seed, "random seed of the sensor noise (default 0)");
  app.add_option("--camera", camera,
                 "camera preset: none, usb (15 fps, td -60 ms) or firewire (30 fps, td +30 ms); default: the "
                 "scenario's");
  app.add_option("--set", sets, "override an option, key=value (repeatable; --list shows keys)")
      ->allow_extra_args(false);  // one value per --set: a scenario after it stays positional
  app.add_option("--config", config_file,
                 "YAML file of option keys and values (as --set; applied before the --set options)");
  app.add_flag("--list", list, "list scenarios and options, then exit");
  app.add_flag("--force", force, "replace a non-empty output folder");
  app.add_flag("--quiet,-q", quiet, "no progress output");
  app.add_option("--urdf", urdf, "robot description (default: the shipped LittleDog)");
  CLI11_PARSE(app, argc, argv);

  try {
    SimScenarioOptions options = ScenarioPreset(scenario.empty() ? "walk_straight" : scenario);
    if (!camera.empty()) {
      std::string error;
      if (!SetCameraPreset(&options, camera, &error)) {
        std::cerr << "freedog-sim: --camera: " << error << "\n";
        return 1;
      }
    }
    OptionSettings settings;
    if (!config_file.empty()) settings = SettingsFromYamlFile(config_file);
    for (const std::string& set : sets) settings.push_back(SettingFromText(set, "--set " + set));
    ApplyScenarioOptions(settings, &options);
    if (list) {
      PrintList(options);
      return 0;
    }
    if (scenario.empty()) {
      std::cerr << "freedog-sim: name a scenario (--list shows them)\n";
      return 1;
    }
    if (out.empty()) {
      std::cerr << "freedog-sim: --out DIR is required\n";
      return 1;
    }
    std::string error;
    if (!options.IsValid(&error)) {
      std::cerr << "freedog-sim: " << error << "\n";
      return 1;
    }
    if (!force && IsNonEmptyDirectory(out)) {
      std::cerr << "freedog-sim: " << out << " exists and is not empty (use --force to replace it)\n";
      return 1;
    }

    const RobotModel robot = urdf.empty() ? RobotModel::LittleDog() : RobotModel::FromUrdfFile(urdf);
    SimProgressCallback progress;
    if (!quiet) {
      // On a terminal one line updated in place; in a log (CI, pipes) a line per 10 %.
      const bool terminal = ::isatty(::fileno(stderr));
      progress = [&scenario, terminal, next_decile = 0](double t, double total) mutable {
        if (terminal) {
          std::fprintf(stderr, "\r[%s] %6.1f / %.1f s simulated", scenario.c_str(), t, total);
          if (t >= total) std::fprintf(stderr, "\n");
        } else if (total > 0 && t >= next_decile * 0.1 * total) {
          std::fprintf(stderr, "[%s] %6.1f / %.1f s simulated\n", scenario.c_str(), t, total);
          while (next_decile * 0.1 * total <= t) ++next_decile;
        }
        std::fflush(stderr);
      };
    }
    // Images stream to a temporary sibling folder (a 56 s walk at 30 fps would not fit in
    // memory decoded); WriteDataset copies them into place and the folder goes.
    SimOutputOptions output;
    struct RemoveOnExit {
      fs::path dir;
      ~RemoveOnExit() {
        std::error_code ec;
        if (!dir.empty()) fs::remove_all(dir, ec);
      }
    } frames_tmp;
    if (options.camera != "none" || options.motion == "markers") {
      fs::path target = fs::absolute(out).lexically_normal();
      if (target.filename().empty()) target = target.parent_path();  // "DIR/"
      frames_tmp.dir =
          target.parent_path() / ("." + target.filename().string() + ".frames." + std::to_string(::getpid()));
      fs::create_directories(frames_tmp.dir);
      output.frame_dir = frames_tmp.dir.string();
    }
    const SimResult result = RunSimulation(robot, options, seed, progress, output);
    WriteOptions write_options;
    write_options.overwrite = force;
    WriteDataset(result.dataset, out, write_options);
    if (!quiet) std::fprintf(stderr, "%s\n", result.summary.BriefReport().c_str());
    std::printf("wrote %s (%s, seed %llu)\n", out.c_str(), options.scenario.c_str(),
                static_cast<unsigned long long>(seed));
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "freedog-sim: " << e.what() << "\n";
    return 1;
  }
}
