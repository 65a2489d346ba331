// The one place where freedog's estimators are listed by name, so that freedog-bench and the
// other tools can run any of them (`--estimators naive,rolling,…`) with any of their options
// (`--set estimator.<name>.<key>=value`, or a YAML file), and record the options they ran with.
#ifndef FREEDOG_ESTIMATION_ESTIMATOR_REGISTRY_H_
#define FREEDOG_ESTIMATION_ESTIMATOR_REGISTRY_H_

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "datasets/dataset.h"
#include "datasets/options_io.h"
#include "estimation/estimator.h"

namespace freedog {

// An estimator made from its options, and the options it was made with (every field, after
// the settings: what results.json records).
struct ConfiguredEstimator {
  std::unique_ptr<Estimator> estimator;
  nlohmann::ordered_json options;
};

struct EstimatorInfo {
  std::string name;         // e.g. "naive"
  std::string description;  // one line for --help and reports
  // Makes the estimator from its defaults with `settings` applied (keys relative to the
  // estimator, e.g. "window.window_nodes"). Throws OptionsError for an unknown key (listing
  // the valid ones) or an unreadable value, std::invalid_argument for invalid options.
  std::function<ConfiguredEstimator(const OptionSettings& settings)> make;
  // Every option key with its default and help.
  std::function<std::vector<OptionKey>()> keys;
  // Needs a camera with markers (cam0/ frames, calibration.yaml's camera, markers.yaml):
  // left out of the default list on datasets without them.
  bool needs_markers = false;
};

// Every built-in estimator, in the order reports list them.
const std::vector<EstimatorInfo>& BuiltinEstimators();

// Whether the dataset has what the estimator needs (the camera and markers.yaml for
// needs_markers); *why (may be null) says what is missing.
bool CanRun(const EstimatorInfo& info, const Dataset& dataset, std::string* why);

// The names of BuiltinEstimators(), in order.
std::vector<std::string> EstimatorNames();

// The entry of an estimator by name. Throws std::invalid_argument listing the known names.
const EstimatorInfo& FindEstimator(const std::string& name);

// A new estimator by name, with its default options or `settings` applied.
std::unique_ptr<Estimator> MakeEstimator(const std::string& name, const OptionSettings& settings = {});
ConfiguredEstimator ConfigureEstimator(const std::string& name, const OptionSettings& settings = {});

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_ESTIMATOR_REGISTRY_H_
