#include "edit/label_tools.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "edit/label_ops.h"

namespace semap {
namespace {

// The expected set, from a predicate on pixel centres written independently of the tools.
PixelSet Where(cv::Size size, const std::function<bool(int, int)>& inside) {
  PixelSet pixels;
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      if (inside(x, y)) pixels.push_back(y * size.width + x);
    }
  }
  return pixels;
}

TEST(LabelTools, BrushDabIsTheDiscOfPixelCentresWithinTheRadius) {
  const cv::Size size(40, 30);
  EXPECT_EQ(BrushPixels(size, {10, 10}, {10, 10}, 3.0), Where(size, [](int x, int y) {
              return (x - 10) * (x - 10) + (y - 10) * (y - 10) <= 9;
            }));
  // A radius of 1 at a pixel centre: the pixel and its 4 neighbours (diagonals are at 1.41).
  EXPECT_EQ(BrushPixels(size, {5, 5}, {5, 5}, 1.0).size(), 5u);
  // Off-centre and clipped at the border: the 2.5-disc around (0.5, 0.5) inside the image.
  EXPECT_EQ(BrushPixels(size, {0.5, 0.5}, {0.5, 0.5}, 2.5), Where(size, [](int x, int y) {
              return (x - 0.5) * (x - 0.5) + (y - 0.5) * (y - 0.5) <= 6.25;
            }));
}

TEST(LabelTools, BrushSegmentIsTheCapsule) {
  const cv::Size size(60, 40);
  // Horizontal stroke from (10, 20) to (40, 20), radius 2: the band |y - 20| <= 2 between the
  // ends plus the end discs.
  const PixelSet expected = Where(size, [](int x, int y) {
    const double dy = y - 20;
    if (x >= 10 && x <= 40) return std::abs(dy) <= 2;
    const double dx = x < 10 ? x - 10 : x - 40;
    return dx * dx + dy * dy <= 4;
  });
  EXPECT_EQ(BrushPixels(size, {10, 20}, {40, 20}, 2.0), expected);
  // A stroke through three points is the union of its two segments.
  PixelSet a = BrushPixels(size, {5, 5}, {30, 30}, 3), b = BrushPixels(size, {30, 30}, {50, 5}, 3);
  a.insert(a.end(), b.begin(), b.end());
  std::sort(a.begin(), a.end());
  a.erase(std::unique(a.begin(), a.end()), a.end());
  EXPECT_EQ(StrokePixels(size, {{5, 5}, {30, 30}, {50, 5}}, 3), a);
}

TEST(LabelTools, PolygonFollowsTheTopLeftRule) {
  const cv::Size size(200, 100);
  // The rectangle (0,0)-(100,50): exactly the 100 x 50 pixels x < 100, y < 50.
  const PixelSet rect = PolygonPixels(size, {{0, 0}, {100, 0}, {100, 50}, {0, 50}});
  EXPECT_EQ(rect, Where(size, [](int x, int y) { return x < 100 && y < 50; }));
  // Two rectangles sharing the edge x = 100 never both take a pixel, and cover the union.
  const PixelSet right = PolygonPixels(size, {{100, 0}, {150, 0}, {150, 50}, {100, 50}});
  EXPECT_EQ(right, Where(size, [](int x, int y) { return x >= 100 && x < 150 && y < 50; }));
  // The triangle (0,0) (100,0) (100,50): on row y the crossings are x = 2y and 100, so
  // the pixels 2y <= x < 100 for y = 0..49.
  EXPECT_EQ(PolygonPixels(size, {{0, 0}, {100, 0}, {100, 50}}),
            Where(size, [](int x, int y) { return y < 50 && 2 * y <= x && x < 100; }));
  // Fewer than three vertices: nothing. Clipped to the image.
  EXPECT_TRUE(PolygonPixels(size, {{0, 0}, {10, 10}}).empty());
  EXPECT_EQ(PolygonPixels(size, {{-50, -50}, {300, -50}, {300, 300}, {-50, 300}}).size(),
            static_cast<size_t>(size.area()));
}

TEST(LabelTools, FloodTakesTheFourConnectedRegionOfTheSeedsLabel) {
  cv::Mat labels(8, 8, CV_8UC1, cv::Scalar(0));
  labels(cv::Rect(2, 2, 3, 3)).setTo(5);  // a square of 5
  labels.at<uint8_t>(5, 5) = 5;           // touches the square only diagonally
  labels(cv::Rect(4, 4, 1, 1)).setTo(5);  // (already in the square)
  const PixelSet square = FloodPixels(labels, {3, 3});
  EXPECT_EQ(square, Where(labels.size(),
                          [](int x, int y) { return x >= 2 && x <= 4 && y >= 2 && y <= 4; }));
  // The background is one region around the square, without the diagonal pixel.
  EXPECT_EQ(FloodPixels(labels, {0, 0}).size(), 64u - 9u - 1u);
  EXPECT_TRUE(FloodPixels(labels, {8, 0}).empty());
}

TEST(LabelTools, SuperpixelsUnderThePointsAndProtection) {
  cv::Mat ids(4, 6, CV_32SC1);
  for (int y = 0; y < 4; ++y) {
    for (int x = 0; x < 6; ++x) ids.at<int>(y, x) = x / 2 + 3 * (y / 2);
  }
  EXPECT_EQ(SuperpixelPixels(ids, {{0.2, 0.4}}), (PixelSet{0, 1, 6, 7}));
  EXPECT_EQ(SuperpixelPixels(ids, {{0, 0}, {5, 3}, {100, 100}}),
            (PixelSet{0, 1, 6, 7, 16, 17, 22, 23}));
  cv::Mat labels(4, 6, CV_8UC1, cv::Scalar(255));
  labels.at<uint8_t>(0, 1) = 3;
  labels.at<uint8_t>(1, 0) = 4;
  const PixelSet all = {0, 1, 6, 7};
  EXPECT_EQ(Protect(all, labels, {Protection::Mode::kVoidOnly, 0}, 255), (PixelSet{0, 7}));
  EXPECT_EQ(Protect(all, labels, {Protection::Mode::kOnlyClass, 3}, 255), (PixelSet{1}));
  EXPECT_EQ(Protect(all, labels, {}, 255), all);
}

}  // namespace
}  // namespace semap
