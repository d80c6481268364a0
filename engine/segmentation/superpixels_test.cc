#include "segmentation/superpixels.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace semap {
namespace {

TEST(Superpixels, CoverTheImageWithConnectedRegions) {
  cv::Mat image(96, 160, CV_8UC3);
  cv::randu(image, 100, 140);  // mild texture, as in a road image
  cv::rectangle(image, {40, 20}, {100, 70}, cv::Scalar(0, 0, 255), cv::FILLED);
  SuperpixelOptions options;
  options.region_size_px = 16;
  const Superpixels s = ComputeSuperpixels(image, options);
  // 10 x 6 grid cells; connectivity merging removes fragments below S^2/4 pixels, so the count
  // stays near the grid (measured 55-65 for this image).
  EXPECT_GT(s.count, 45);
  EXPECT_LT(s.count, 90);
  // Every id is one 4-connected region.
  for (int id = 0; id < s.count; ++id) {
    cv::Mat mask = s.labels == id, components;
    EXPECT_EQ(cv::connectedComponents(mask, components, 4), 2) << "superpixel " << id;
  }
  double min_id, max_id;
  cv::minMaxLoc(s.labels, &min_id, &max_id);
  EXPECT_EQ(min_id, 0);
  EXPECT_EQ(max_id, s.count - 1);
  std::printf("superpixels: %d\n", s.count);
  EXPECT_THROW(ComputeSuperpixels(cv::Mat(8, 8, CV_8UC3), options), Error);
}

}  // namespace
}  // namespace semap
