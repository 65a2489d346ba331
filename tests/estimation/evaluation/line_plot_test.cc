// The plot writer: a figure of the expected size lands on disk as a PNG, series are drawn in
// their panel, and bad options are refused before anything is written.
#include "estimation/evaluation/line_plot.h"

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

namespace freedog {
namespace {

std::vector<PlotPanel> TwoPanels() {
  PlotPanel error;
  error.y_label = "tracking error (m)";
  PlotSeries sine;
  sine.label = "sine";
  for (int i = 0; i <= 100; ++i) {
    sine.x.push_back(0.55 * i);
    sine.y.push_back(0.1 + 0.05 * std::sin(0.2 * i));
  }
  error.series.push_back(sine);
  PlotPanel flight{"foot in flight", {}, 0.0, 4.0, {"none", "FL", "FR", "HL", "HR"}};
  PlotSeries feet{"", {0, 10, 20, 30, 40, 55}, {1, 4, 2, 3, 0, 0}, true};
  flight.series.push_back(feet);
  return {error, flight};
}

TEST(LinePlotTest, RendersPanelsAtTheRequestedSize) {
  LinePlotOptions options;
  options.title = "test";
  const cv::Mat image = RenderLinePlot(TwoPanels(), options);
  // 40 top + 50 bottom margins, two 300 px panels and one 20 px gap.
  EXPECT_EQ(image.rows, 40 + 50 + 2 * 300 + 20);
  EXPECT_EQ(image.cols, 1200);
  // The first series is drawn in the first palette colour (BGR 178,114,0) somewhere in
  // the first panel: count pixels close to it.
  int coloured = 0;
  for (int r = 40; r < 340; ++r) {
    for (int c = 90; c < 1000; ++c) {
      const cv::Vec3b px = image.at<cv::Vec3b>(r, c);
      if (std::abs(px[0] - 178) < 10 && std::abs(px[1] - 114) < 10 && px[2] < 10) ++coloured;
    }
  }
  // A 2 px line across ~900 px of width covers well over 900 pixels.
  EXPECT_GT(coloured, 900);
}

// Markers: two far-apart points drawn as dots leave the plot between them empty, as a line
// would not.
TEST(LinePlotTest, MarkersAreDotsNotALine) {
  auto coloured_pixels = [](bool markers) {
    PlotPanel panel;
    panel.y_label = "y";
    PlotSeries two{"", {0.0, 1.0}, {0.0, 1.0}};
    two.markers = markers;
    panel.series.push_back(two);
    const cv::Mat image = RenderLinePlot({panel}, LinePlotOptions());
    int coloured = 0;
    for (int r = 0; r < image.rows; ++r) {
      for (int c = 0; c < 1000; ++c) {
        const cv::Vec3b px = image.at<cv::Vec3b>(r, c);
        if (std::abs(px[0] - 178) < 10 && std::abs(px[1] - 114) < 10 && px[2] < 10) ++coloured;
      }
    }
    return coloured;
  };
  // A 2 px diagonal over ~900 x 270 px covers > 1000 pixels; two 3 px dots ~60.
  EXPECT_GT(coloured_pixels(false), 1000);
  EXPECT_LT(coloured_pixels(true), 100);
  EXPECT_GT(coloured_pixels(true), 10);
}

TEST(LinePlotTest, WritesAPngAndRefusesBadOptions) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("freedog_plot_test_" + std::to_string(::getpid()) + ".png");
  WriteLinePlotPng(TwoPanels(), {}, path.string());
  const cv::Mat read = cv::imread(path.string());
  EXPECT_EQ(read.cols, 1200);
  std::filesystem::remove(path);

  LinePlotOptions bad;
  bad.width_px = 10;
  EXPECT_THROW(WriteLinePlotPng(TwoPanels(), bad, path.string()), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_THROW(RenderLinePlot({}, {}), std::invalid_argument);
}

}  // namespace
}  // namespace freedog
