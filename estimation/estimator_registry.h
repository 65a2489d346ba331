// The one place where freedog's estimators are listed by name, so that freedog-bench and the
// other tools can run any of them (`--estimators naive,rolling,…`).
#ifndef FREEDOG_ESTIMATION_ESTIMATOR_REGISTRY_H_
#define FREEDOG_ESTIMATION_ESTIMATOR_REGISTRY_H_

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "estimation/estimator.h"

namespace freedog {

struct EstimatorInfo {
  std::string name;         // e.g. "naive"
  std::string description;  // one line for --help and reports
  std::function<std::unique_ptr<Estimator>()> make;
};

// Every built-in estimator, in the order reports list them.
const std::vector<EstimatorInfo>& BuiltinEstimators();

// The names of BuiltinEstimators(), in order.
std::vector<std::string> EstimatorNames();

// A new estimator by name. Throws std::invalid_argument listing the known names.
std::unique_ptr<Estimator> MakeEstimator(const std::string& name);

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_ESTIMATOR_REGISTRY_H_
