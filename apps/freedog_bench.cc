// freedog-bench: run estimators on datasets and score them against the reference
// trajectory (mocap, else simulator truth), as in the thesis's Fig. 4.5 (§4.4).
//
//   freedog-bench DATASET... [--estimators naive,rolling,...] [--out DIR]
//   freedog-bench --scenario walk_straight --seeds 0-9 [--set key=value ...] [--out DIR]
//   freedog-bench ... [--config FILE] [--set estimator.<name>.<key>=value ...]
//   freedog-bench --list-options [NAME]
//
// Options: `--set estimator.<name>.<key>=value` sets an estimator's option (keys from
// --list-options, e.g. estimator.fused_leg_imu.window.window_nodes=20); any other --set key
// is a scenario option (freedog-sim --list). --config FILE reads the same from YAML:
//
//   scenario: {friction: 0.3}
//   estimator:
//     fused_leg_imu: {rolling_correction: true, window: {window_nodes: 20}}
//
// applied before the --set settings. results.json records the scenario options, the
// settings, and every record's effective estimator options.
//
// Writes DIR/<dataset>/<estimator>.tum (TUM trajectories), DIR/<dataset>/<estimator>.camera.csv
// (the online camera calibration over time, for the estimators that make one; with the true
// calibration also <estimator>.camera.png, its errors against time),
// DIR/<dataset>/error.png (error against time, distance travelled, foot in flight),
// DIR/results.json and DIR/results.md.
// Every input is read and every estimator name checked before anything is written, so a
// bad dataset leaves no partial results behind.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "datasets/dataset.h"
#include "datasets/options_io.h"
#include "datasets/robot_order.h"
#include "datasets/sim/sim_scenario_options.h"
#include "datasets/sim/simulation.h"
#include "estimation/estimator_registry.h"
#include "estimation/evaluation/benchmark_report.h"
#include "estimation/evaluation/benchmark_run.h"
#include "kinematics/robot_model.h"

namespace fs = std::filesystem;
using namespace freedog;

namespace {

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream stream(text);
  for (std::string item; std::getline(stream, item, ',');) {
    if (!item.empty()) items.push_back(item);
  }
  return items;
}

// "0-9", "3", "0,2,5-7".
std::vector<uint64_t> ParseSeeds(const std::string& text) {
  std::vector<uint64_t> seeds;
  for (const std::string& part : SplitList(text)) {
    const size_t dash = part.find('-');
    try {
      size_t used = 0;
      if (dash == std::string::npos) {
        seeds.push_back(std::stoull(part, &used));
        if (used != part.size()) throw std::invalid_argument(part);
      } else {
        const uint64_t first = std::stoull(part.substr(0, dash));
        const uint64_t last = std::stoull(part.substr(dash + 1));
        if (last < first || last - first > 10000) throw std::invalid_argument(part);
        for (uint64_t s = first; s <= last; ++s) seeds.push_back(s);
      }
    } catch (const std::exception&) {
      throw std::invalid_argument("--seeds: cannot read '" + part + "' (use e.g. 0-9 or 0,3,5)");
    }
  }
  if (seeds.empty()) throw std::invalid_argument("--seeds: no seed given");
  return seeds;
}

struct NamedDataset {
  std::string name;
  Dataset dataset;
};

// The settings of a run: from --config (keys `scenario.*` and `estimator.<name>.*`), then
// --set (keys `estimator.<name>.*`; any other key is a scenario option, as freedog-sim's).
struct RunSettings {
  OptionSettings scenario;
  std::map<std::string, OptionSettings> estimators;                 // by estimator name
  nlohmann::ordered_json record = nlohmann::ordered_json::array();  // as given, for results.json
};

void AddSetting(const OptionSetting& setting, bool from_config, RunSettings* run) {
  const std::string& key = setting.key;
  if (key.rfind("estimator.", 0) == 0) {
    const std::string rest = key.substr(10);
    const size_t dot = rest.find('.');
    if (dot == std::string::npos || dot == 0) {
      throw OptionsError(setting.source + ": expected estimator.<name>.<key>, got '" + key + "'");
    }
    const std::string name = rest.substr(0, dot);
    FindEstimator(name);  // throws, listing the known names
    run->estimators[name].push_back({rest.substr(dot + 1), setting.value, setting.source});
  } else if (key.rfind("scenario.", 0) == 0) {
    run->scenario.push_back({key.substr(9), setting.value, setting.source});
  } else if (!from_config) {
    run->scenario.push_back(setting);
  } else {
    throw OptionsError(setting.source + ": unknown key '" + key +
                       "' (a config file holds scenario: and estimator:)");
  }
  YAML::Emitter text;
  text << YAML::Flow << setting.value;
  run->record.push_back({{"key", key}, {"value", text.c_str()}, {"source", setting.source}});
}

void PrintOptionKeys(const std::string& only) {
  for (const EstimatorInfo& e : BuiltinEstimators()) {
    if (!only.empty() && e.name != only) continue;
    std::printf("%s: %s\n", e.name.c_str(), e.description.c_str());
    for (const OptionKey& k : e.keys()) {
      std::printf("  estimator.%s.%s=%s  %s\n", e.name.c_str(), k.key.c_str(), k.value.c_str(),
                  k.help.c_str());
    }
  }
}

// The scenario's datasets, one per seed, with their options described for results.json.
std::vector<NamedDataset> SimulateDatasets(const std::string& scenario, const OptionSettings& settings,
                                           const std::string& seeds_text, const RobotModel& robot,
                                           std::string* description) {
  SimScenarioOptions options = ScenarioPreset(scenario);
  ApplyScenarioOptions(settings, &options);
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("scenario options: " + error);
  *description = DescribeScenarioOptions(options);
  std::vector<NamedDataset> datasets;
  for (uint64_t seed : ParseSeeds(seeds_text)) {
    const std::string name = scenario + "_seed" + std::to_string(seed);
    std::fprintf(stderr, "simulating %s ...\n", name.c_str());
    SimResult result = RunSimulation(robot, options, seed);
    std::fprintf(stderr, "  %s\n", result.summary.BriefReport().c_str());
    datasets.push_back({name, std::move(result.dataset)});
  }
  return datasets;
}

// Recorded datasets, read whole (a malformed one throws before anything runs) and mapped to
// the robot's joint and foot order, the order the estimators read.
std::vector<NamedDataset> ReadDatasets(const std::vector<std::string>& dirs, const RobotModel& robot) {
  std::vector<NamedDataset> datasets;
  for (const std::string& dir : dirs) {
    std::string name = fs::path(dir).lexically_normal().filename().string();
    if (name.empty() || name == ".")
      name = fs::absolute(dir).lexically_normal().parent_path().filename().string();
    std::fprintf(stderr, "reading %s ...\n", dir.c_str());
    Dataset dataset = ReadDataset(dir);
    MapToRobotOrder(robot, &dataset);
    datasets.push_back({name, std::move(dataset)});
  }
  return datasets;
}

// One estimator, made with its settings, over one dataset; its line of progress on stderr.
BenchmarkRun RunOne(const NamedDataset& d, const std::string& name, const OptionSettings& settings,
                    const RobotModel& robot) {
  ConfiguredEstimator configured = ConfigureEstimator(name, settings);
  BenchmarkRun run = RunBenchmark(d.dataset, d.name, robot, name, *configured.estimator);
  run.record.options = std::move(configured.options);
  const BenchmarkRecord& r = run.record;
  char slips[96] = "";
  if (r.slips.events > 0 || r.slips.decisions > 0) {
    std::snprintf(slips, sizeof(slips), ", slips %zu found of %zu (P %.2f R %.2f)", r.slips.decisions,
                  r.slips.events, r.slips.precision, r.slips.recall);
  }
  std::fprintf(stderr,
               "  %-28s %-18s final %6.2f cm (%5.1f %% of %.3f m), ATE %5.2f cm, contacts "
               "P %.3f R %.3f%s, %6.0fx real time%s\n",
               d.name.c_str(), name.c_str(), 100 * r.final_error_m, r.drift_pct_of_displacement,
               r.displacement_m, 100 * r.ate_rmse_m, r.contact_min_precision, r.contact_min_recall, slips,
               r.realtime_factor, r.health.rejected || r.health.degraded ? "  (see notes)" : "");
  return run;
}

// TUM trajectories and plots per dataset, results.md and results.json; returns the table.
std::string WriteOutputs(const std::string& out, const std::vector<NamedDataset>& datasets,
                         std::map<std::string, std::vector<BenchmarkRun>>& runs_by_dataset,
                         const std::vector<BenchmarkRecord>& records, const nlohmann::ordered_json& config,
                         bool plots) {
  fs::create_directories(out);
  for (const NamedDataset& d : datasets) {
    const fs::path folder = fs::path(out) / d.name;
    fs::create_directories(folder);
    for (const BenchmarkRun& run : runs_by_dataset[d.name]) {
      WriteTumTrajectory(run.trajectory, (folder / (run.record.estimator + ".tum")).string());
      if (!run.camera_calibrations.empty()) {
        WriteCameraCalibrationCsv(d.dataset, run.camera_calibrations,
                                  (folder / (run.record.estimator + ".camera.csv")).string());
        const std::optional<Calibration>& truth = d.dataset.truth.calibration;
        if (plots && truth && truth->T_b_c && truth->td_s) {
          WriteCameraCalibrationPlot(d.dataset, d.name + " " + run.record.estimator, run.camera_calibrations,
                                     (folder / (run.record.estimator + ".camera.png")).string());
        }
      }
    }
    if (plots) WriteErrorPlot(d.dataset, d.name, runs_by_dataset[d.name], (folder / "error.png").string());
  }
  const std::string table = ResultsMarkdown(records);
  WriteTextFileAtomically(table, (fs::path(out) / "results.md").string());
  WriteResultsJson(records, (fs::path(out) / "results.json").string(), config);
  return table;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "freedog-bench: run estimators on datasets and score them against mocap or simulator "
      "truth (final error from the known start, drift % of distance, ATE, RPE, speed)"};
  std::vector<std::string> dataset_dirs;
  std::string estimators_text;
  std::string scenario;
  std::string seeds_text = "0";
  std::vector<std::string> settings;
  std::string config_file;
  std::string list_options;
  std::string out = "bench_out";
  bool no_plots = false;
  bool force = false;

  std::string estimator_help =
      "comma-separated estimators (default: all that the dataset supports; the marker ones need cam0/ and "
      "markers.yaml):";
  for (const EstimatorInfo& e : BuiltinEstimators()) {
    estimator_help += "\n  " + e.name + ": " + e.description;
  }
  app.add_option("datasets", dataset_dirs, "dataset folders (freedog-dataset version 1)");
  app.add_option("--estimators", estimators_text, estimator_help);
  app.add_option("--scenario", scenario,
                 "simulate this scenario (see freedog-sim --list) instead of reading datasets");
  app.add_option("--seeds", seeds_text, "seeds to simulate with --scenario, e.g. 0-9")->capture_default_str();
  app.add_option("--set", settings,
                 "key=value (repeatable): estimator.<name>.<key>=value for an estimator option "
                 "(--list-options), any other key a scenario option for --scenario (freedog-sim --list)");
  app.add_option("--config", config_file,
                 "YAML file of settings, applied before --set: scenario: {key: value}, "
                 "estimator: {<name>: {key: value}}");
  app.add_option("--list-options", list_options,
                 "print every estimator option (or NAME's) with its default, then exit")
      ->expected(0, 1)
      ->default_str("");
  app.add_option("--out", out, "output folder")->capture_default_str();
  std::string calibration_file;
  app.add_option("--calibration", calibration_file,
                 "calibration.yaml to use instead of each dataset's (e.g. what freedog-calibrate all wrote)")
      ->check(CLI::ExistingFile);
  app.add_flag("--no-plots", no_plots, "skip the PNG plots");
  app.add_flag("--force", force, "write into a non-empty output folder");
  CLI11_PARSE(app, argc, argv);

  try {
    if (app.count("--list-options")) {
      if (!list_options.empty()) FindEstimator(list_options);
      PrintOptionKeys(list_options);
      return 0;
    }
    RunSettings run_settings;
    if (!config_file.empty()) {
      for (const OptionSetting& s : SettingsFromYamlFile(config_file)) AddSetting(s, true, &run_settings);
    }
    for (const std::string& text : settings)
      AddSetting(SettingFromText(text, "--set " + text), false, &run_settings);
    if (!run_settings.scenario.empty() && scenario.empty()) {
      throw std::invalid_argument("scenario options need --scenario (" +
                                  run_settings.scenario.front().source + ")");
    }
    if (dataset_dirs.empty() == scenario.empty()) {
      throw std::invalid_argument("give either dataset folders or --scenario (not both)");
    }
    std::vector<std::string> estimators =
        estimators_text.empty() ? EstimatorNames() : SplitList(estimators_text);
    // Every estimator made once before anything runs: unknown names and options fail here.
    for (const std::string& name : estimators) ConfigureEstimator(name, run_settings.estimators[name]);
    for (const auto& [name, given] : run_settings.estimators) {
      if (std::find(estimators.begin(), estimators.end(), name) == estimators.end()) {
        throw std::invalid_argument(given.front().source + ": estimator '" + name +
                                    "' is not run (--estimators)");
      }
    }
    if (fs::exists(out) && !fs::is_empty(out) && !force) {
      throw std::invalid_argument("output folder " + out + " is not empty (use --force)");
    }

    const RobotModel robot = RobotModel::LittleDog();
    std::string scenario_description;
    std::vector<NamedDataset> datasets =
        scenario.empty()
            ? ReadDatasets(dataset_dirs, robot)
            : SimulateDatasets(scenario, run_settings.scenario, seeds_text, robot, &scenario_description);
    if (!calibration_file.empty()) {
      // The estimators read their noise figures and the camera from calibration.yaml
      // (Options::FromCalibration): replace every dataset's, before any estimator runs.
      const Calibration calibration = ReadCalibrationYaml(calibration_file, calibration_file);
      for (NamedDataset& d : datasets) d.dataset.calibration = calibration;
      std::fprintf(stderr, "calibration: %s replaces the datasets' calibration.yaml\n",
                   calibration_file.c_str());
    }

    // Runs every estimator on every dataset before writing anything.
    std::vector<BenchmarkRecord> records;
    std::map<std::string, std::vector<BenchmarkRun>> runs_by_dataset;
    for (const NamedDataset& d : datasets) {
      for (const std::string& name : estimators) {
        std::string why;
        if (!CanRun(FindEstimator(name), d.dataset, &why)) {
          // Asked for by name it is an error; in the default list it is left out.
          if (!estimators_text.empty())
            throw std::invalid_argument(name + " cannot run on " + d.name + ": " + why);
          std::fprintf(stderr, "  %-28s %-18s left out: %s\n", d.name.c_str(), name.c_str(), why.c_str());
          continue;
        }
        BenchmarkRun run = RunOne(d, name, run_settings.estimators[name], robot);
        records.push_back(run.record);
        runs_by_dataset[d.name].push_back(std::move(run));
      }
    }

    nlohmann::ordered_json config;
    if (!scenario_description.empty()) config["scenario"] = scenario_description;
    if (!calibration_file.empty()) config["calibration"] = calibration_file;
    config["settings"] = run_settings.record;
    const std::string table = WriteOutputs(out, datasets, runs_by_dataset, records, config, !no_plots);
    std::printf("%s\n", table.c_str());
    std::printf("results: %s/results.json, %s/results.md", out.c_str(), out.c_str());
    if (!no_plots) std::printf(", plots: %s/<dataset>/error.png", out.c_str());
    std::printf("\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "freedog-bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
