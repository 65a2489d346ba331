#include "estimation/evaluation/benchmark_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "datasets/number_format.h"
#include "estimation/evaluation/line_plot.h"

namespace freedog {
namespace {

// A double for results.json: NaN and infinities become null (JSON has neither).
nlohmann::ordered_json JsonNumber(double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nullptr; }

struct Spread {
  double median = std::nan(""), min = std::nan(""), max = std::nan("");
  size_t count = 0;
};

Spread SpreadOf(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  Spread s;
  s.count = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const size_t mid = v.size() / 2;
  s.median = v.size() % 2 ? v[mid] : 0.5 * (v[mid - 1] + v[mid]);
  s.min = v.front();
  s.max = v.back();
  return s;
}

std::string Cell(const Spread& s, double scale, int decimals) {
  if (s.count == 0) return "–";
  char buffer[96];
  if (s.count == 1) {
    std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, s.median * scale);
  } else {
    std::snprintf(buffer, sizeof(buffer), "%.*f (%.*f–%.*f)", decimals, s.median * scale, decimals,
                  s.min * scale, decimals, s.max * scale);
  }
  return buffer;
}

}  // namespace

std::optional<double> ThesisFinalErrorM(const std::string& estimator) {
  if (estimator == "naive") return 0.14;
  if (estimator == "rolling" || estimator == "rolling_bc" || estimator == "rolling_mocap") return 0.06;
  if (estimator == "kinodynamic" || estimator == "kinodynamic_euler") return 0.19;
  return std::nullopt;
}

nlohmann::ordered_json RecordJson(const BenchmarkRecord& r) {
  nlohmann::ordered_json out;
  out["dataset"] = r.dataset;
  out["scenario"] = r.scenario;
  out["seed"] = r.seed;
  out["estimator"] = r.estimator;
  out["reference"] = r.reference;
  out["poses"] = r.poses;
  out["distance_m"] = JsonNumber(r.distance_m);
  out["displacement_m"] = JsonNumber(r.displacement_m);
  out["duration_s"] = JsonNumber(r.duration_s);
  out["final_error_m"] = JsonNumber(r.final_error_m);
  out["max_error_m"] = JsonNumber(r.max_error_m);
  out["drift_pct"] = JsonNumber(r.drift_pct);
  out["drift_pct_of_displacement"] = JsonNumber(r.drift_pct_of_displacement);
  out["yaw_drift_rad"] = JsonNumber(r.yaw_drift_rad);
  out["ate_rmse_m"] = JsonNumber(r.ate_rmse_m);
  out["rpe_trans_pct"] = JsonNumber(r.rpe_trans_pct);
  out["contact_min_precision"] = JsonNumber(r.contact_min_precision);
  out["contact_min_recall"] = JsonNumber(r.contact_min_recall);
  out["slip_events"] = r.slips.events;
  out["slip_decisions"] = r.slips.decisions;
  out["slip_precision"] = JsonNumber(r.slips.precision);
  out["slip_recall"] = JsonNumber(r.slips.recall);
  out["wall_s"] = JsonNumber(r.wall_s);
  out["realtime_factor"] = JsonNumber(r.realtime_factor);
  out["nees_samples"] = r.nees_samples;
  out["nees_pose_mean"] = JsonNumber(r.nees_pose_mean);
  out["nees_position_mean"] = JsonNumber(r.nees_position_mean);
  if (r.camera.reported) {
    const CameraScore& c = r.camera;
    nlohmann::ordered_json camera;
    camera["T_b_c"] = {{"translation", {c.p_b_c.x(), c.p_b_c.y(), c.p_b_c.z()}},
                       {"rotation", {c.q_b_c.w(), c.q_b_c.x(), c.q_b_c.y(), c.q_b_c.z()}}};
    camera["td_s"] = JsonNumber(c.td_s);
    camera["T_b_c_position_error_m"] = JsonNumber(c.T_b_c_position_error_m);
    camera["T_b_c_rotation_error_rad"] = JsonNumber(c.T_b_c_rotation_error_rad);
    camera["td_error_s"] = JsonNumber(c.td_error_s);
    camera["nees"] = JsonNumber(c.nees);
    camera["converged_after_s"] = JsonNumber(c.converged_after_s);
    camera["error_with_markers_rms_m"] = JsonNumber(c.error_with_markers_rms_m);
    camera["error_without_markers_rms_m"] = JsonNumber(c.error_without_markers_rms_m);
    camera["seconds_with_markers"] = JsonNumber(c.seconds_with_markers);
    camera["markers"] = c.markers;
    camera["markers_scored"] = c.markers_scored;
    camera["marker_position_error_max_m"] = JsonNumber(c.marker_position_error_max_m);
    camera["marker_position_error_median_m"] = JsonNumber(c.marker_position_error_median_m);
    camera["marker_rotation_error_max_rad"] = JsonNumber(c.marker_rotation_error_max_rad);
    nlohmann::ordered_json marker_errors = nlohmann::ordered_json::array();
    for (const MarkerError& e : c.marker_errors) {
      nlohmann::ordered_json m;
      m["family"] = e.family;
      m["id"] = e.id;
      m["observations"] = e.observations;
      m["position_error_m"] = JsonNumber(e.position_error_m);
      m["rotation_error_rad"] = JsonNumber(e.rotation_error_rad);
      m["position_nees"] = JsonNumber(e.position_nees);
      marker_errors.push_back(m);
    }
    camera["marker_errors"] = marker_errors;
    out["camera"] = camera;
  }
  out["rejected"] = r.health.rejected;
  out["degraded"] = r.health.degraded;
  out["notes"] = r.health.notes;
  if (!r.options.is_null()) out["options"] = r.options;
  return out;
}

std::string ResultsJson(const std::vector<BenchmarkRecord>& records, const nlohmann::ordered_json& config) {
  nlohmann::ordered_json out;
  if (!config.is_null()) out["config"] = config;
  out["records"] = nlohmann::ordered_json::array();
  for (const BenchmarkRecord& r : records) out["records"].push_back(RecordJson(r));
  return out.dump(2) + "\n";
}

void WriteResultsJson(const std::vector<BenchmarkRecord>& records, const std::string& path,
                      const nlohmann::ordered_json& config) {
  WriteTextFileAtomically(ResultsJson(records, config), path);
}

std::string ResultsMarkdown(const std::vector<BenchmarkRecord>& records) {
  // Group by scenario, then estimator, keeping first-seen order.
  std::vector<std::pair<std::string, std::string>> keys;
  std::map<std::pair<std::string, std::string>, std::vector<const BenchmarkRecord*>> groups;
  for (const BenchmarkRecord& r : records) {
    const auto key = std::make_pair(r.scenario.empty() ? r.dataset : r.scenario, r.estimator);
    if (!groups.count(key)) keys.push_back(key);
    groups[key].push_back(&r);
  }
  std::ostringstream out;
  out << "Median over datasets, (min–max) when there are several. Errors are unaligned, from the "
         "known start pose, as in the thesis's Fig. 4.5; ATE is after SE(3) alignment. "
         "Displacement is start to end (the thesis's \"0.8 m travelled\"), path the length "
         "of the reference track including the body's sway.\n\n";
  out << "| scenario | estimator | runs | displacement (m) | path (m) | final error (cm) | "
         "% of displacement | % of path | thesis (cm) | max error (cm) | ATE RMSE (cm) | "
         "RPE (% per 0.2 m) | yaw drift (deg) | real-time factor |\n";
  out << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& key : keys) {
    const auto& group = groups[key];
    auto collect = [&](double BenchmarkRecord::*field) {
      std::vector<double> v;
      for (const BenchmarkRecord* r : group) v.push_back(r->*field);
      return SpreadOf(v);
    };
    const std::optional<double> thesis = ThesisFinalErrorM(key.second);
    char thesis_cell[32] = "–";
    if (thesis) std::snprintf(thesis_cell, sizeof(thesis_cell), "%.0f", *thesis * 100.0);
    out << "| " << key.first << " | " << key.second << " | " << group.size() << " | "
        << Cell(collect(&BenchmarkRecord::displacement_m), 1.0, 3) << " | "
        << Cell(collect(&BenchmarkRecord::distance_m), 1.0, 3) << " | "
        << Cell(collect(&BenchmarkRecord::final_error_m), 100.0, 2) << " | "
        << Cell(collect(&BenchmarkRecord::drift_pct_of_displacement), 1.0, 2) << " | "
        << Cell(collect(&BenchmarkRecord::drift_pct), 1.0, 2) << " | " << thesis_cell << " | "
        << Cell(collect(&BenchmarkRecord::max_error_m), 100.0, 2) << " | "
        << Cell(collect(&BenchmarkRecord::ate_rmse_m), 100.0, 2) << " | "
        << Cell(collect(&BenchmarkRecord::rpe_trans_pct), 1.0, 2) << " | "
        << Cell(collect(&BenchmarkRecord::yaw_drift_rad), 180.0 / M_PI, 2) << " | "
        << Cell(collect(&BenchmarkRecord::realtime_factor), 1.0, 0) << " |\n";
  }
  // Consistency: the mean NEES over every covariance-reporting run of a group, against the
  // 95 % bounds of a mean of that many chi-square variables.
  bool header = false;
  for (const auto& key : keys) {
    double pose_sum = 0.0, position_sum = 0.0;
    size_t n = 0;
    for (const BenchmarkRecord* r : groups[key]) {
      if (r->nees_samples == 0) continue;
      pose_sum += r->nees_pose_mean * static_cast<double>(r->nees_samples);
      position_sum += r->nees_position_mean * static_cast<double>(r->nees_samples);
      n += r->nees_samples;
    }
    if (n == 0) continue;
    if (!header) {
      out << "\nConsistency of the reported pose covariance (NEES, mean over all runs' samples; "
             "ideal: 6 for the pose, 3 for the position):\n\n"
             "| scenario | estimator | samples | pose NEES | 95 % bounds | position NEES | 95 % bounds |\n"
             "|---|---|---|---|---|---|---|\n";
      header = true;
    }
    double lo6, hi6, lo3, hi3;
    MeanChiSquareBounds(6, n, &lo6, &hi6);
    MeanChiSquareBounds(3, n, &lo3, &hi3);
    char line[256];
    std::snprintf(line, sizeof(line), "| %s | %s | %zu | %.2f | %.2f–%.2f | %.2f | %.2f–%.2f |\n",
                  key.first.c_str(), key.second.c_str(), n, pose_sum / n, lo6, hi6, position_sum / n, lo3,
                  hi3);
    out << line;
  }
  // One row per run of an estimator that calibrates the camera online.
  bool camera_header = false;
  for (const BenchmarkRecord& r : records) {
    if (!r.camera.reported) continue;
    if (!camera_header) {
      out << "\nCamera calibrated online (final estimate against truth/calibration.yaml; error while a "
             "marker is in view: unaligned RMS within 0.2 s of an observed image):\n\n"
             "| dataset | estimator | T_b_c error (mm) | (deg) | td error (ms) | NEES (7 dof) | "
             "error with markers (mm) | without (mm) |\n"
             "|---|---|---|---|---|---|---|---|\n";
      camera_header = true;
    }
    const CameraScore& c = r.camera;
    char line[320];
    std::snprintf(line, sizeof(line), "| %s | %s | %.2f | %.3f | %.2f | %.1f | %.2f | %.2f |\n",
                  r.dataset.c_str(), r.estimator.c_str(), 1e3 * c.T_b_c_position_error_m,
                  c.T_b_c_rotation_error_rad * 180.0 / M_PI, 1e3 * c.td_error_s, c.nees,
                  1e3 * c.error_with_markers_rms_m, 1e3 * c.error_without_markers_rms_m);
    out << line;
  }
  return out.str();
}

void WriteCameraCalibrationCsv(const Dataset& dataset, const std::vector<CameraCalibrationEstimate>& history,
                               const std::string& path) {
  const std::optional<Calibration>& truth = dataset.truth.calibration;
  const bool with_truth = truth && truth->T_b_c && truth->td_s;
  const int64_t t0 = dataset.joints.empty() ? 0 : dataset.joints.front().t_ns;
  std::string text =
      "t_s,x,y,z,qx,qy,qz,qw,td_s,sigma_x,sigma_y,sigma_z,sigma_rx,sigma_ry,sigma_rz,sigma_td,"
      "extrinsic_held,td_held";
  text += with_truth ? ",position_error_m,rotation_error_rad,td_error_s\n" : "\n";
  for (const CameraCalibrationEstimate& e : history) {
    char t[32];
    std::snprintf(t, sizeof(t), "%.6f", 1e-9 * static_cast<double>(e.t_ns - t0));
    text += t;
    for (double v :
         {e.p_b_c.x(), e.p_b_c.y(), e.p_b_c.z(), e.q_b_c.x(), e.q_b_c.y(), e.q_b_c.z(), e.q_b_c.w(), e.td_s})
      text += "," + FormatDouble(v);
    for (int k = 0; k < 7; ++k) {
      const double variance = e.covariance(k, k);
      text += ",";
      if (std::isfinite(variance) && variance >= 0.0) text += FormatDouble(std::sqrt(variance));
    }
    text += e.extrinsic_held ? ",1" : ",0";
    text += e.td_held ? ",1" : ",0";
    if (with_truth) {
      const Eigen::Matrix<double, 7, 1> d = CameraCalibrationError(e, *truth->T_b_c, *truth->td_s);
      text += "," + FormatDouble(d.head<3>().norm()) + "," + FormatDouble(d.segment<3>(3).norm()) + "," +
              FormatDouble(std::abs(d(6)));
    }
    text += "\n";
  }
  WriteTextFileAtomically(text, path);
}

void WriteCameraCalibrationPlot(const Dataset& dataset, const std::string& title,
                                const std::vector<CameraCalibrationEstimate>& history,
                                const std::string& path) {
  const std::optional<Calibration>& truth = dataset.truth.calibration;
  if (history.empty() || !truth || !truth->T_b_c || !truth->td_s)
    throw std::invalid_argument(
        "WriteCameraCalibrationPlot: needs a calibration history and the true calibration");
  const int64_t t0 = dataset.joints.empty() ? history.front().t_ns : dataset.joints.front().t_ns;
  // One panel per quantity, from 0 to three times its target (the start, far off, is clipped)
  // with the target drawn across it.
  struct Quantity {
    const char* label;
    double target;
    double scale;  // from the error's unit to the label's
    int row;       // of the tangent error [dp; dphi; dtd]
  };
  const Quantity quantities[3] = {{"T_b_c translation error (mm)", 3.0, 1e3, 0},
                                  {"T_b_c rotation error (deg)", 0.3, 180.0 / M_PI, 3},
                                  {"td error (ms)", 2.0, 1e3, 6}};
  std::vector<PlotPanel> panels;
  for (const Quantity& q : quantities) {
    PlotPanel panel;
    panel.y_label = q.label;
    panel.y_min = 0.0;
    panel.y_max = 3.0 * q.target;
    PlotSeries error, target, held;
    error.label = "error";
    target.label = "target";
    held.label = q.row == 6 ? "held (td)" : "held (T_b_c)";
    held.steps = true;
    for (const CameraCalibrationEstimate& e : history) {
      const double t = 1e-9 * static_cast<double>(e.t_ns - t0);
      const Eigen::Matrix<double, 7, 1> d = CameraCalibrationError(e, *truth->T_b_c, *truth->td_s);
      const double value = q.row == 6 ? std::abs(d(6)) : d.segment<3>(q.row).norm();
      error.x.push_back(t);
      error.y.push_back(q.scale * value);
      held.x.push_back(t);
      held.y.push_back((q.row == 6 ? e.td_held : e.extrinsic_held) ? 0.2 * q.target : 0.0);
    }
    target.x = {error.x.front(), error.x.back()};
    target.y = {q.target, q.target};
    panel.series = {error, target, held};
    panels.push_back(std::move(panel));
  }
  LinePlotOptions options;
  options.title = title + ": camera calibration error (held: the raised step)";
  options.panel_height_px = 220;
  WriteLinePlotPng(panels, options, path);
}

void WriteErrorPlot(const Dataset& dataset, const std::string& dataset_name,
                    const std::vector<BenchmarkRun>& runs, const std::string& path) {
  std::vector<PlotPanel> panels;
  PlotPanel error;
  error.y_label = "tracking error (m)";
  for (const BenchmarkRun& run : runs) {
    PlotSeries s;
    s.label = run.record.estimator;
    s.x = run.error_time_s;
    s.y = run.error_m;
    error.series.push_back(std::move(s));
  }
  panels.push_back(std::move(error));

  std::string source;
  const std::vector<StampedPose> reference = ReferenceTrajectory(dataset, &source);
  PlotPanel distance;
  distance.y_label = "distance travelled (m, " + source + ")";
  PlotSeries travelled;
  travelled.label = "path";
  PlotSeries from_start;
  from_start.label = "from start";
  std::vector<Eigen::Vector3d> points;
  for (const StampedPose& pose : reference) points.push_back(pose.p);
  const std::vector<double> along = DistanceAlongPath(points);
  for (size_t i = 0; i < reference.size(); ++i) {
    travelled.x.push_back(1e-9 * static_cast<double>(reference[i].t_ns - reference.front().t_ns));
    travelled.y.push_back(along[i]);
    from_start.x.push_back(travelled.x.back());
    from_start.y.push_back((reference[i].p - reference.front().p).norm());
  }
  distance.series.push_back(std::move(travelled));
  distance.series.push_back(std::move(from_start));
  panels.push_back(std::move(distance));

  if (!dataset.truth.contacts.empty() && !dataset.foot_names.empty()) {
    // Which foot is in flight: 0 none, k = 1 + index of the (first) foot out of contact.
    PlotPanel flight;
    flight.y_label = "foot in flight (truth)";
    flight.y_tick_labels.push_back("none");
    for (const std::string& f : dataset.foot_names) {
      std::string upper = f;
      std::transform(upper.begin(), upper.end(), upper.begin(), ::toupper);
      flight.y_tick_labels.push_back(upper);
    }
    flight.y_min = -0.5;
    flight.y_max = static_cast<double>(dataset.foot_names.size()) + 0.5;
    PlotSeries feet;
    feet.steps = true;
    for (const ContactSample& c : dataset.truth.contacts) {
      int in_flight = 0;
      for (size_t k = 0; k < c.contact.size(); ++k) {
        if (!c.contact[k]) {
          in_flight = static_cast<int>(k) + 1;
          break;
        }
      }
      feet.x.push_back(1e-9 * static_cast<double>(c.t_ns - reference.front().t_ns));
      feet.y.push_back(in_flight);
    }
    flight.series.push_back(std::move(feet));
    panels.push_back(std::move(flight));
  }
  LinePlotOptions options;
  options.title = dataset_name + (dataset.info.scenario.empty() ? "" : " (" + dataset.info.scenario + ")");
  WriteLinePlotPng(panels, options, path);
}

}  // namespace freedog
