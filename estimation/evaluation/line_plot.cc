#include "estimation/evaluation/line_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "datasets/atomic_file.h"

namespace freedog {
namespace {

// A colour-blind-safe palette (Okabe & Ito 2008), BGR.
const cv::Scalar kPalette[] = {
    {178, 114, 0}, {0, 94, 213},   {115, 158, 0},  {167, 121, 204},
    {0, 159, 230}, {233, 180, 86}, {66, 228, 240}, {0, 0, 0},
};
constexpr int kPaletteSize = sizeof(kPalette) / sizeof(kPalette[0]);

constexpr int kLeftMargin = 90;
constexpr int kRightMargin = 200;  // legend
constexpr int kTopMargin = 40;
constexpr int kBottomMargin = 50;
constexpr int kPanelGap = 20;
const cv::Scalar kAxisColour(40, 40, 40);
const cv::Scalar kGridColour(225, 225, 225);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

// "Nice" tick spacing (1, 2 or 5 times a power of ten) giving about `target` ticks.
double TickStep(double range, int target) {
  if (!(range > 0.0)) return 1.0;
  const double raw = range / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double r = raw / magnitude;
  const double nice = r < 1.5 ? 1.0 : r < 3.5 ? 2.0 : r < 7.5 ? 5.0 : 10.0;
  return nice * magnitude;
}

std::string TickText(double value, double step) {
  char buffer[32];
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, std::abs(value) < 1e-12 ? 0.0 : value);
  return buffer;
}

struct Range {
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    if (std::isfinite(v)) {
      min = std::min(min, v);
      max = std::max(max, v);
    }
  }
  bool valid() const { return min <= max; }
  void Pad(double fraction) {
    if (!valid()) {
      min = 0.0;
      max = 1.0;
    } else if (max - min < 1e-12) {
      min -= 0.5;
      max += 0.5;
    } else {
      const double pad = fraction * (max - min);
      min -= pad;
      max += pad;
    }
  }
};

void PutText(cv::Mat& image, const std::string& text, cv::Point at, double scale, const cv::Scalar& colour,
             int thickness = 1) {
  cv::putText(image, text, at, kFont, scale, colour, thickness, cv::LINE_AA);
}

int TextWidth(const std::string& text, double scale) {
  int baseline = 0;
  return cv::getTextSize(text, kFont, scale, 1, &baseline).width;
}

}  // namespace

bool LinePlotOptions::IsValid(std::string* error) const {
  if (width_px < kLeftMargin + kRightMargin + 100 || width_px > 10000) {
    if (error) *error = "width_px must be between 390 and 10000";
    return false;
  }
  if (panel_height_px < 80 || panel_height_px > 5000) {
    if (error) *error = "panel_height_px must be between 80 and 5000";
    return false;
  }
  return true;
}

cv::Mat RenderLinePlot(const std::vector<PlotPanel>& panels, const LinePlotOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("LinePlotOptions: " + error);
  if (panels.empty()) throw std::invalid_argument("RenderLinePlot: no panels");
  const int n = static_cast<int>(panels.size());
  const int height = kTopMargin + kBottomMargin + n * options.panel_height_px + (n - 1) * kPanelGap;
  cv::Mat image(height, options.width_px, CV_8UC3, cv::Scalar(255, 255, 255));

  // Shared x range over every series of every panel.
  Range x_range;
  for (const PlotPanel& panel : panels) {
    for (const PlotSeries& s : panel.series) {
      for (double x : s.x) x_range.Add(x);
    }
  }
  if (!x_range.valid()) x_range = Range{0.0, 1.0};
  if (x_range.max - x_range.min < 1e-12) x_range.max = x_range.min + 1.0;
  const double x_step = TickStep(x_range.max - x_range.min, 10);

  const int plot_left = kLeftMargin;
  const int plot_right = options.width_px - kRightMargin;
  auto to_px_x = [&](double x) {
    return plot_left + (x - x_range.min) / (x_range.max - x_range.min) * (plot_right - plot_left);
  };

  if (!options.title.empty()) {
    PutText(image, options.title, {plot_left, 26}, 0.7, kAxisColour, 2);
  }

  int colour_index = 0;
  for (int p = 0; p < n; ++p) {
    const PlotPanel& panel = panels[p];
    const int top = kTopMargin + p * (options.panel_height_px + kPanelGap);
    const int bottom = top + options.panel_height_px;

    Range y_range;
    if (panel.y_min < panel.y_max) {
      y_range = Range{panel.y_min, panel.y_max};
    } else {
      for (const PlotSeries& s : panel.series) {
        for (double y : s.y) y_range.Add(y);
      }
      y_range.Pad(0.05);
    }
    auto to_px_y = [&](double y) {
      return bottom - (y - y_range.min) / (y_range.max - y_range.min) * (bottom - top);
    };

    // Grid and ticks.
    const bool labelled = !panel.y_tick_labels.empty();
    const double y_step = labelled ? 1.0 : TickStep(y_range.max - y_range.min, 5);
    for (double y = std::ceil(y_range.min / y_step) * y_step; y <= y_range.max + 1e-9 * y_step; y += y_step) {
      const int py = static_cast<int>(std::lround(to_px_y(y)));
      cv::line(image, {plot_left, py}, {plot_right, py}, kGridColour, 1);
      std::string text = TickText(y, y_step);
      if (labelled) {
        const long index = std::lround(y);
        text = index >= 0 && index < static_cast<long>(panel.y_tick_labels.size())
                   ? panel.y_tick_labels[index]
                   : "";
      }
      PutText(image, text, {plot_left - 8 - TextWidth(text, 0.45), py + 5}, 0.45, kAxisColour);
    }
    for (double x = std::ceil(x_range.min / x_step) * x_step; x <= x_range.max + 1e-9 * x_step; x += x_step) {
      const int px = static_cast<int>(std::lround(to_px_x(x)));
      cv::line(image, {px, top}, {px, bottom}, kGridColour, 1);
      if (p == n - 1) {
        const std::string text = TickText(x, x_step);
        PutText(image, text, {px - TextWidth(text, 0.45) / 2, bottom + 20}, 0.45, kAxisColour);
      }
    }
    cv::rectangle(image, {plot_left, top}, {plot_right, bottom}, kAxisColour, 1);

    // Y label, written horizontally above the panel's left edge (Hershey fonts do not rotate).
    PutText(image, panel.y_label, {plot_left + 6, top + 18}, 0.5, kAxisColour, 1);

    // Series, clipped to the panel.
    cv::Mat roi = image(cv::Rect(plot_left, top, plot_right - plot_left + 1, bottom - top + 1));
    int legend_y = top + 20;
    for (const PlotSeries& s : panel.series) {
      const cv::Scalar colour = kPalette[colour_index++ % kPaletteSize];
      std::vector<cv::Point> points;
      const size_t count = std::min(s.x.size(), s.y.size());
      auto point = [&](double x, double y) {
        return cv::Point(static_cast<int>(std::lround(to_px_x(x))) - plot_left,
                         static_cast<int>(std::lround(to_px_y(y))) - top);
      };
      for (size_t i = 0; i < count; ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
          if (points.size() > 1 && !s.markers) cv::polylines(roi, points, false, colour, 2, cv::LINE_AA);
          points.clear();
          continue;
        }
        if (s.steps && i > 0 && std::isfinite(s.y[i - 1])) points.push_back(point(s.x[i], s.y[i - 1]));
        points.push_back(point(s.x[i], s.y[i]));
      }
      if (s.markers) {
        for (const cv::Point& p : points) cv::circle(roi, p, 3, colour, cv::FILLED, cv::LINE_AA);
      } else if (points.size() > 1) {
        cv::polylines(roi, points, false, colour, 2, cv::LINE_AA);
      }
      if (points.size() == 1) cv::circle(roi, points[0], 2, colour, cv::FILLED);

      if (!s.label.empty()) {
        cv::line(image, {plot_right + 12, legend_y - 5}, {plot_right + 36, legend_y - 5}, colour, 3);
        PutText(image, s.label, {plot_right + 42, legend_y}, 0.45, kAxisColour);
        legend_y += 20;
      }
    }
  }
  PutText(image, options.x_label,
          {(plot_left + plot_right) / 2 - TextWidth(options.x_label, 0.5) / 2, height - 12}, 0.5,
          kAxisColour);
  return image;
}

void WriteLinePlotPng(const std::vector<PlotPanel>& panels, const LinePlotOptions& options,
                      const std::string& path) {
  const cv::Mat image = RenderLinePlot(panels, options);
  WriteFileAtomically(path, [&image](const std::string& temporary) { return cv::imwrite(temporary, image); });
}

}  // namespace freedog
