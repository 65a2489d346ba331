// PNG line plots of time series (error against time, distance travelled, feet in flight),
// drawn with OpenCV so that every tool writes its figures without a plotting runtime.
// Panels are stacked vertically and share the x axis, in the style of the thesis's
// Fig. 4.5 (tracking error, distance travelled and the foot in flight against time).
#ifndef FREEDOG_ESTIMATION_EVALUATION_LINE_PLOT_H_
#define FREEDOG_ESTIMATION_EVALUATION_LINE_PLOT_H_

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace freedog {

struct PlotSeries {
  std::string label;
  std::vector<double> x;
  std::vector<double> y;
  // Drawn as a step function (value held until the next sample): for discrete signals
  // such as which foot is in flight.
  bool steps = false;
  // Drawn as dots, unconnected: for scattered per-frame estimates (inliers, outliers).
  bool markers = false;
};

struct PlotPanel {
  std::string y_label;
  std::vector<PlotSeries> series;
  // Fixed y range; when min >= max the range is fitted to the data with a 5 % margin.
  double y_min = 0.0;
  double y_max = 0.0;
  // Optional labels for integer y values (e.g. 0 -> "none", 1 -> "FL"); empty: numbers.
  std::vector<std::string> y_tick_labels;
};

struct LinePlotOptions {
  std::string title;
  std::string x_label = "time (s)";
  int width_px = 1200;        // whole figure
  int panel_height_px = 300;  // each panel
  bool IsValid(std::string* error) const;
};

// Renders the panels into a BGR image.
cv::Mat RenderLinePlot(const std::vector<PlotPanel>& panels, const LinePlotOptions& options);

// Renders and writes a PNG atomically (temporary file, then rename). Throws
// std::runtime_error naming the path if it cannot be written.
void WriteLinePlotPng(const std::vector<PlotPanel>& panels, const LinePlotOptions& options,
                      const std::string& path);

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_EVALUATION_LINE_PLOT_H_
