// What freedog-bench writes: results.json (one record per dataset and estimator), a Markdown
// table of medians and spreads over seeds, and Fig. 4.5-style plots.
#ifndef FREEDOG_ESTIMATION_EVALUATION_BENCHMARK_REPORT_H_
#define FREEDOG_ESTIMATION_EVALUATION_BENCHMARK_REPORT_H_

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "datasets/atomic_file.h"
#include "estimation/evaluation/benchmark_run.h"

namespace freedog {

// The figure the thesis reports for an estimator after its 40-step trial (§4.4, Fig. 4.5),
// in metres, when there is one: naive 0.14, rolling / rolling_mocap 0.06, kinodynamic 0.19.
std::optional<double> ThesisFinalErrorM(const std::string& estimator);

// results.json: {"config": {...}, "records": [ {dataset, scenario, seed, estimator,
// reference, poses, distance_m, displacement_m, duration_s, final_error_m, max_error_m,
// drift_pct, drift_pct_of_displacement, yaw_drift_rad, ate_rmse_m, rpe_trans_pct,
// contact_min_precision, contact_min_recall, wall_s, realtime_factor, nees_samples,
// nees_pose_mean, nees_position_mean, rejected, degraded, notes, options}, … ]}: `config`
// (left out when null) is what the run was asked for (freedog-bench writes the scenario
// options and the settings), `options` every record's effective estimator options. NaN is
// written as null. Written atomically (temporary file, then rename). Throws
// std::runtime_error naming the path on failure.
void WriteResultsJson(const std::vector<BenchmarkRecord>& records, const std::string& path,
                      const nlohmann::ordered_json& config = nullptr);
std::string ResultsJson(const std::vector<BenchmarkRecord>& records,
                        const nlohmann::ordered_json& config = nullptr);

// Markdown: per scenario and estimator, the median and the min–max spread over seeds of
// the final error (cm and % of distance), ATE RMSE, RPE, yaw drift and real-time factor,
// and the thesis's figure beside it.
std::string ResultsMarkdown(const std::vector<BenchmarkRecord>& records);

// An estimator's online camera calibration over time as CSV, one row per estimate:
// t_s (since the dataset's first joint sample), x y z qx qy qz qw (T_b_c), td_s, the 1-sigma
// of [dp (B); dphi (C); dtd] (sigma_x … sigma_td, empty when not computed), extrinsic_held
// and td_held (0/1), and, when the dataset has the true calibration, position_error_m,
// rotation_error_rad and td_error_s. Written atomically; throws std::runtime_error naming
// the path on failure.
void WriteCameraCalibrationCsv(const Dataset& dataset, const std::vector<CameraCalibrationEstimate>& history,
                               const std::string& path);

// The online camera calibration against time for one run, when the dataset has the true
// calibration: T_b_c's translation error (mm) and rotation error (deg), td's error (ms), and
// whether T_b_c and td were held by the excitation test. Throws std::invalid_argument for an
// empty history or a dataset without the truth, std::runtime_error when the PNG cannot be
// written.
void WriteCameraCalibrationPlot(const Dataset& dataset, const std::string& title,
                                const std::vector<CameraCalibrationEstimate>& history,
                                const std::string& path);

// Fig. 4.5 of the thesis for one dataset: tracking error against time for every estimator,
// distance travelled, and which foot is in flight (from the dataset's truth contacts when
// present, otherwise that panel is left out).
void WriteErrorPlot(const Dataset& dataset, const std::string& dataset_name,
                    const std::vector<BenchmarkRun>& runs, const std::string& path);

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_EVALUATION_BENCHMARK_REPORT_H_
