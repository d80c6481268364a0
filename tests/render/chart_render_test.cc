// Render tests of the report's charts (ui/chart_renderer.h): each kind drawn from fixed data,
// compared with its baseline PNG (image_compare.h), and checked for the layers a reader needs:
// every series in its colour, the current frame's marker, the heat map's cells in place.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "image_compare.h"
#include "ui/chart_renderer.h"

namespace semap::render_testing {
namespace {

using ui::report::Chart;
using ui::report::Series;

const cv::Size kSize(640, 400);

#define SEMAP_REQUIRE_DISPLAY()                                           \
  do {                                                                    \
    if (std::getenv("DISPLAY") == nullptr) GTEST_SKIP() << "no X server"; \
  } while (0)

// Pixels within 30 levels of `rgb` in each channel.
int PixelsOf(const cv::Mat& bgr, const Rgb& rgb) {
  const cv::Scalar c(rgb[2], rgb[1], rgb[0]);
  cv::Mat near;
  cv::inRange(bgr, c - cv::Scalar::all(30), c + cv::Scalar::all(30), near);
  return cv::countNonZero(near);
}

constexpr Rgb kBlue{31, 119, 180}, kOrange{255, 127, 14}, kGrey{90, 90, 90}, kRed{214, 39, 40};

// A trajectory from above (equal axes) beside its truth, a lost frame, and frame 30 marked.
TEST(ChartRenderTest, TrajectoryWithTruthLostFrameAndMarker) {
  SEMAP_REQUIRE_DISPLAY();
  Chart chart{.id = "trajectory",
              .title = "Trajectory from above",
              .x_label = "x, right (m)",
              .y_label = "z, forward (m)",
              .equal_axes = true};
  Series truth{.name = "ground truth", .color = kGrey, .width = 6};
  Series estimate{.name = "odometry", .color = kBlue};
  for (int i = 0; i <= 60; ++i) {
    const double t = i / 60.0;
    truth.x.push_back(20 * t * t);
    truth.y.push_back(60 * t);
    estimate.x.push_back(20 * t * t + 1.5 * t);
    estimate.y.push_back(60 * t - 0.5 * t);
  }
  chart.frame_x = estimate.x;
  chart.frame_y = estimate.y;
  Series lost{.name = "lost frames", .color = kOrange, .style = Series::Style::kPoints};
  lost.x = {estimate.x[45]};
  lost.y = {estimate.y[45]};
  chart.series = {truth, estimate, lost};
  const cv::Mat image = ui::RenderChart(ui::report::MarkFrame(chart, 30), kSize);
  ASSERT_EQ(image.size(), kSize);
  std::printf("grey %d, blue %d, orange %d, red %d pixels\n", PixelsOf(image, kGrey),
              PixelsOf(image, kBlue), PixelsOf(image, kOrange), PixelsOf(image, kRed));
  // Measured at 640x400: 2,668 grey, 639 blue, 537 orange and 509 red pixels; half of each
  // must show (the grey counts the axes and the grid too).
  EXPECT_GT(PixelsOf(image, kGrey), 1300);
  EXPECT_GT(PixelsOf(image, kBlue), 320);
  EXPECT_GT(PixelsOf(image, kOrange), 270);
  EXPECT_GT(PixelsOf(image, kRed), 250);
  EXPECT_EQ(CheckAgainstBaseline(image, "chart_trajectory"), "");
}

// Two series of bars per class, side by side, under upright class names.
TEST(ChartRenderTest, BarsByCategoryInTwoSeries) {
  SEMAP_REQUIRE_DISPLAY();
  Chart chart{
      .id = "class_recall",
      .title = "Recall per class",
      .x_label = "class",
      .y_label = "recall (%)",
      .kind = Chart::Kind::kCategories,
      .categories = {"road", "building", "vehicle", "pedestrian", "pavement", "tree", "sky"}};
  chart.series = {{.name = "classifier",
                   .y = {99, 91, 86, 16, 97, 98, 99},
                   .color = kBlue,
                   .style = Series::Style::kBars},
                  {.name = "CRF",
                   .y = {99.5, 95, 89, 14, 97, 99, 99.5},
                   .color = kOrange,
                   .style = Series::Style::kBars}};
  const cv::Mat image = ui::RenderChart(chart, kSize);
  // Measured: 47,711 blue and 48,474 orange pixels (the CRF's bars are 1.2 % taller in sum).
  const int blue = PixelsOf(image, kBlue), orange = PixelsOf(image, kOrange);
  std::printf("blue %d, orange %d pixels\n", blue, orange);
  EXPECT_GT(blue, 40000);
  EXPECT_GT(orange, blue);
  EXPECT_EQ(CheckAgainstBaseline(image, "chart_bars"), "");

  // The CRF's bars in the classes' own colours instead (the report's per-class charts): road's
  // bar is road's purple, sky's is sky's grey, and only the legend's swatch keeps the series'
  // orange. Measured: 7,980 road, 8,345 sky and 231 orange pixels (48,474 orange before).
  chart.series[1].bar_colors = {{128, 64, 128}, {128, 0, 0},   {64, 0, 128},   {64, 64, 0},
                                {60, 40, 222},  {128, 128, 0}, {128, 128, 128}};
  const cv::Mat coloured = ui::RenderChart(chart, kSize);
  std::printf("road %d, sky %d, orange %d pixels\n", PixelsOf(coloured, {128, 64, 128}),
              PixelsOf(coloured, {128, 128, 128}), PixelsOf(coloured, kOrange));
  EXPECT_GT(PixelsOf(coloured, {128, 64, 128}), 6000);
  EXPECT_GT(PixelsOf(coloured, {128, 128, 128}), 6000);
  EXPECT_LT(PixelsOf(coloured, kOrange), 400);
}

// A 4x4 confusion matrix: rows top to bottom, each cell centred on its two class ticks, the
// colour scale beside it.
TEST(ChartRenderTest, HeatMapCellsUnderTheirTicks) {
  SEMAP_REQUIRE_DISPLAY();
  Chart chart{.id = "confusion",
              .title = "Confusion",
              .x_label = "predicted class",
              .y_label = "true class",
              .kind = Chart::Kind::kHeatMap,
              .categories = {"road", "building", "vehicle", "sky"}};
  chart.cells = {1, 0,   0,   0,  //
                 0, 0.8, 0.2, 0,  //
                 0, 0.5, 0.5, 0,  //
                 0, 0,   0,   1};
  const cv::Mat image = ui::RenderChart(chart, kSize);
  EXPECT_EQ(CheckAgainstBaseline(image, "chart_heat_map"), "");
  // The darkest blue (value 1) fills two of the sixteen cells: the top-left and bottom-right
  // (left of the colour scale at x = 578, whose top is that blue too).
  cv::Mat dark;
  cv::inRange(image(cv::Rect(0, 0, 574, kSize.height)), cv::Scalar(90, 40, 0),
              cv::Scalar(120, 60, 20), dark);
  const cv::Rect box = cv::boundingRect(dark);
  ASSERT_GT(cv::countNonZero(dark), 1000);
  const cv::Moments m = cv::moments(dark, true);
  const cv::Point2d centre(m.m10 / m.m00, m.m01 / m.m00);
  EXPECT_NEAR(centre.x, box.x + box.width / 2.0, 3);  // the two cells are symmetric
  EXPECT_NEAR(centre.y, box.y + box.height / 2.0, 3);
  EXPECT_GT(box.width, kSize.width / 3);  // they lie at opposite corners of the plot
  chart.cells.pop_back();
  EXPECT_THROW(ui::RenderChart(chart, kSize), Error);
}

// A histogram: bars on a numeric axis, standing on zero.
TEST(ChartRenderTest, HistogramBarsOnANumericAxis) {
  SEMAP_REQUIRE_DISPLAY();
  Chart chart{.id = "depth_error_histogram",
              .title = "Relative depth error",
              .x_label = "relative error (%)",
              .y_label = "share of the pixels (%)"};
  Series share{.name = "10 frames", .color = kBlue, .style = Series::Style::kBars};
  for (int b = 0; b < 40; ++b) {
    share.x.push_back((b + 0.5) * 0.5);
    share.y.push_back(40.0 / (1 + b * b * 0.3));
  }
  chart.series = {share};
  const cv::Mat image = ui::RenderChart(chart, kSize);
  std::printf("blue %d pixels\n", PixelsOf(image, kBlue));
  EXPECT_GT(PixelsOf(image, kBlue), 8000);  // measured 10,462
  EXPECT_EQ(CheckAgainstBaseline(image, "chart_histogram"), "");
}

}  // namespace
}  // namespace semap::render_testing
