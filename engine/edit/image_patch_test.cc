#include "edit/image_patch.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <random>

namespace semap {
namespace {

bool Same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::countNonZero(a != b) == 0;
}

TEST(ImagePatch, DiffAppliesAndRevertsExactly) {
  cv::Mat before(37, 53, CV_8UC1), after;
  cv::randu(before, 0, 12);
  after = before.clone();
  after(cv::Rect(3, 4, 10, 6)).setTo(7);
  after.at<uint8_t>(36, 52) = 200;
  const ImagePatch patch = ImagePatch::Diff(before, after);
  // Exactly the pixels that differ, no more.
  EXPECT_EQ(static_cast<int>(patch.pixels()), cv::countNonZero(before != after));
  cv::Mat image = before.clone();
  patch.Apply(image);
  EXPECT_TRUE(Same(image, after));
  patch.Revert(image);
  EXPECT_TRUE(Same(image, before));
}

TEST(ImagePatch, FillSkipsPixelsAlreadyAtTheValueAndRepeats) {
  cv::Mat image(4, 5, CV_8UC1, cv::Scalar(1));
  image.at<uint8_t>(0, 1) = 3;
  const ImagePatch patch = ImagePatch::Fill(image, {2, 1, 1, 7, 0}, 3);
  EXPECT_EQ(patch.Offsets(), (std::vector<std::int32_t>{0, 2, 7}));  // 1 already holds 3
  cv::Mat painted = image.clone();
  patch.Apply(painted);
  EXPECT_EQ(painted.at<uint8_t>(0, 0), 3);
  EXPECT_EQ(painted.at<uint8_t>(1, 2), 3);
  EXPECT_EQ(cv::countNonZero(painted != image), 3);
}

TEST(ImagePatch, SixteenBitInstancesAndCopyFromAnotherLabelling) {
  cv::Mat image(6, 6, CV_16UC1, cv::Scalar(0)), source(6, 6, CV_16UC1, cv::Scalar(0));
  source.at<uint16_t>(2, 3) = 40000;
  source.at<uint16_t>(5, 5) = 513;
  const ImagePatch patch = ImagePatch::CopyFrom(image, {15, 35, 0}, source);
  EXPECT_EQ(patch.pixels(), 2u);  // pixel 0 is equal in both
  patch.Apply(image);
  EXPECT_EQ(image.at<uint16_t>(2, 3), 40000);
  EXPECT_EQ(image.at<uint16_t>(5, 5), 513);
}

// Merging two patches equals applying them one after the other, for random overlapping edits,
// and a pixel painted and painted back drops out.
TEST(ImagePatch, MergeEqualsSequentialApplication) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    cv::Mat start(20, 30, CV_8UC1);
    cv::randu(start, 0, 4);
    cv::Mat middle = start.clone(), end;
    std::vector<std::int32_t> a, b;
    for (int i = 0; i < 60; ++i) a.push_back(static_cast<std::int32_t>(rng() % 600));
    for (int i = 0; i < 60; ++i) b.push_back(static_cast<std::int32_t>(rng() % 600));
    const ImagePatch first = ImagePatch::Fill(start, a, static_cast<std::uint16_t>(rng() % 4));
    first.Apply(middle);
    end = middle.clone();
    const ImagePatch second = ImagePatch::Fill(middle, b, static_cast<std::uint16_t>(rng() % 4));
    second.Apply(end);
    const ImagePatch merged = ImagePatch::Merge(first, second);
    EXPECT_EQ(static_cast<int>(merged.pixels()), cv::countNonZero(start != end)) << trial;
    cv::Mat image = start.clone();
    merged.Apply(image);
    ASSERT_TRUE(Same(image, end)) << trial;
    merged.Revert(image);
    ASSERT_TRUE(Same(image, start)) << trial;
  }
}

// A stroke's patch costs memory for the pixels it changed, not for the image: a 20-pixel
// brush dab on a 1241x376 label image holds about 300 pixels, a few kilobytes.
TEST(ImagePatch, MemoryIsProportionalToTheChangedPixels) {
  cv::Mat labels(376, 1241, CV_8UC1, cv::Scalar(0));
  std::vector<std::int32_t> disc;
  for (int y = -10; y <= 10; ++y) {
    for (int x = -10; x <= 10; ++x) {
      if (x * x + y * y <= 100) disc.push_back((200 + y) * 1241 + 600 + x);
    }
  }
  const ImagePatch patch = ImagePatch::Fill(labels, disc, 5);
  EXPECT_EQ(patch.pixels(), disc.size());
  EXPECT_LT(patch.bytes(), 8 * disc.size() + 512);
  EXPECT_LT(patch.bytes(), labels.total() / 50);
}

}  // namespace
}  // namespace semap
