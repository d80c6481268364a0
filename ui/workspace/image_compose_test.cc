#include "ui/workspace/image_compose.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "ui/workspace/mesh_coloring.h"

namespace semap::ui {
namespace {

// A 4x2 grey frame; left half labelled road (0), right half void; depth 10 m on the top row.
FrameImages MakeFrame() {
  FrameImages frame;
  frame.index = 7;
  frame.left = cv::Mat(2, 4, CV_8UC1, cv::Scalar(100));
  frame.right = cv::Mat(2, 4, CV_8UC1, cv::Scalar(200));
  frame.gt_labels = cv::Mat(2, 4, CV_8UC1, cv::Scalar(255));
  frame.gt_labels(cv::Rect(0, 0, 2, 2)).setTo(0);
  frame.gt_depth = cv::Mat::zeros(2, 4, CV_32FC1);
  frame.gt_depth.row(0).setTo(10.0f);
  return frame;
}

TEST(ImageComposeTest, LabelOverlayBlendsTheClassColourAtTheOpacityAndSkipsVoid) {
  const LabelSet labels = LabelSet::Load("road13");
  ImageViewOptions options;
  options.opacity = 0.25;
  const cv::Mat out = ComposeImage(MakeFrame(), labels, options);
  ASSERT_EQ(out.type(), CV_8UC3);
  const Rgb road = labels.at(0).color;
  const cv::Vec3b blended = out.at<cv::Vec3b>(0, 0);
  // BGR: 0.75 * 100 + 0.25 * colour, rounded.
  EXPECT_NEAR(blended[2], 75 + 0.25 * road[0], 1);
  EXPECT_NEAR(blended[1], 75 + 0.25 * road[1], 1);
  EXPECT_NEAR(blended[0], 75 + 0.25 * road[2], 1);
  EXPECT_EQ(out.at<cv::Vec3b>(0, 3), cv::Vec3b(100, 100, 100));  // void: untouched
}

TEST(ImageComposeTest, RightImageAndMissingOverlayShowThePlainImage) {
  const LabelSet labels = LabelSet::Load("road13");
  ImageViewOptions options;
  options.side = ImageSide::kRight;
  EXPECT_EQ(ComposeImage(MakeFrame(), labels, options).at<cv::Vec3b>(0, 0),
            cv::Vec3b(200, 200, 200));
  options.side = ImageSide::kLeft;
  options.source = OverlaySource::kPrediction;  // the frame has no predicted labels
  EXPECT_EQ(ComposeImage(MakeFrame(), labels, options).at<cv::Vec3b>(0, 0),
            cv::Vec3b(100, 100, 100));
}

TEST(ImageComposeTest, DepthColourMapIsBlackWithoutDepthAndRampsWithDistance) {
  cv::Mat depth = (cv::Mat_<float>(1, 4) << 0, 1, 25, 100);
  depth.at<float>(0, 0) = 0;
  const cv::Mat colored = DepthColorMap(depth, 50);
  EXPECT_EQ(colored.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 0));
  // Turbo: near is blue-ish (B > R), the far end (saturated beyond 50 m) red-ish (R > B).
  EXPECT_GT(colored.at<cv::Vec3b>(0, 1)[0], colored.at<cv::Vec3b>(0, 1)[2]);
  EXPECT_GT(colored.at<cv::Vec3b>(0, 3)[2], colored.at<cv::Vec3b>(0, 3)[0]);
  const Rgb end = TurboColor(1.0);
  EXPECT_EQ(colored.at<cv::Vec3b>(0, 3), cv::Vec3b(end[2], end[1], end[0]));
}

TEST(ImageComposeTest, SideBySideStacksGroundTruthOverPredictionAndMapsClicksBack) {
  const LabelSet labels = LabelSet::Load("road13");
  FrameImages frame = MakeFrame();
  frame.left = cv::Mat(40, 60, CV_8UC1, cv::Scalar(100));
  frame.gt_labels = cv::Mat(40, 60, CV_8UC1, cv::Scalar(0));
  frame.gt_depth.release();
  ImageViewOptions options;
  options.side_by_side = true;
  const cv::Mat out = ComposeImage(frame, labels, options);
  EXPECT_EQ(out.size(), cv::Size(60, 120));  // ground truth, prediction, errors
  EXPECT_EQ(ComparisonPanels(options), 3);
  // The prediction panel has no prediction: plain image away from the caption.
  EXPECT_EQ(out.at<cv::Vec3b>(75, 55), cv::Vec3b(100, 100, 100));
  EXPECT_NE(out.at<cv::Vec3b>(35, 55), cv::Vec3b(100, 100, 100));
  EXPECT_EQ(out.at<cv::Vec3b>(115, 55), cv::Vec3b(50, 50, 50));  // no errors to show: dimmed
  EXPECT_EQ(FramePixel({5, 45}, {60, 40}, options), cv::Point(5, 5));
  EXPECT_EQ(FramePixel({5, 85}, {60, 40}, options), cv::Point(5, 5));
  EXPECT_FALSE(FramePixel({5, 120}, {60, 40}, options));
  // Right and wrong: the ground truth is road (0) everywhere; predict building (1) on the left.
  frame.pred_labels = cv::Mat(40, 60, CV_8UC1, cv::Scalar(0));
  frame.pred_labels.colRange(0, 20).setTo(1);
  const cv::Mat scored = ComposeImage(frame, labels, options);
  EXPECT_EQ(scored.at<cv::Vec3b>(115, 5), cv::Vec3b(40, 40, 230));   // wrong: red
  EXPECT_EQ(scored.at<cv::Vec3b>(115, 55), cv::Vec3b(60, 170, 60));  // right: green
  options.overlay = ImageOverlay::kDepth;                            // depth has no error panel
  EXPECT_EQ(ComparisonPanels(options), 2);
  options.side_by_side = false;
  EXPECT_FALSE(FramePixel({5, 45}, {60, 40}, options));
}

TEST(ImageComposeTest, DescribePixelNamesClassesAndDepth) {
  const std::string text = DescribePixel(MakeFrame(), LabelSet::Load("road13"), {1, 0});
  EXPECT_NE(text.find("frame 7, pixel (1, 0)"), std::string::npos);
  EXPECT_NE(text.find("ground truth: road"), std::string::npos);
  EXPECT_NE(text.find("depth (ground truth): 10 m"), std::string::npos);
  EXPECT_NE(DescribePixel(MakeFrame(), LabelSet::Load("road13"), {3, 1}).find("void"),
            std::string::npos);
}

// Issue 23 B7: with the right image chosen, the overlay no longer vanishes silently (a caption
// says it is of the left camera), and "gt vs prediction" compares on the left image, not the
// same raw right image twice.
TEST(ImageComposeTest, TheRightImageSaysWhereTheOverlayWentAndTheComparisonStaysLeft) {
  const LabelSet labels = LabelSet::Load("road13");
  FrameImages frame;
  frame.left = cv::Mat(60, 400, CV_8UC1, cv::Scalar(100));
  frame.right = cv::Mat(60, 400, CV_8UC1, cv::Scalar(200));
  frame.gt_labels = cv::Mat(60, 400, CV_8UC1, cv::Scalar(0));
  frame.pred_labels = cv::Mat(60, 400, CV_8UC1, cv::Scalar(1));
  ImageViewOptions options;
  options.side = ImageSide::kRight;
  const cv::Mat right = ComposeImage(frame, labels, options);
  const cv::Mat plain(60, 400, CV_8UC3, cv::Scalar(200, 200, 200));
  EXPECT_GT(cv::norm(right.rowRange(0, 30), plain.rowRange(0, 30), cv::NORM_L1), 0);  // caption
  EXPECT_EQ(cv::norm(right.rowRange(40, 60), plain.rowRange(40, 60), cv::NORM_L1), 0);
  options.overlay = ImageOverlay::kNone;  // nothing to explain
  EXPECT_EQ(cv::norm(ComposeImage(frame, labels, options), plain, cv::NORM_L1), 0);

  options.overlay = ImageOverlay::kLabels;
  options.side_by_side = true;
  const cv::Mat both = ComposeImage(frame, labels, options);
  ASSERT_EQ(both.size(), cv::Size(400, 180));  // with the error map
  const cv::Vec3b top = both.at<cv::Vec3b>(50, 390), bottom = both.at<cv::Vec3b>(110, 390);
  EXPECT_NE(top, bottom);  // ground truth road over prediction class 1
  EXPECT_NE(top, cv::Vec3b(200, 200, 200));
  options.side = ImageSide::kLeft;
  const cv::Mat left = ComposeImage(frame, labels, options);
  EXPECT_EQ(left.at<cv::Vec3b>(50, 390), top);
  EXPECT_EQ(left.at<cv::Vec3b>(110, 390), bottom);
}

// The depth overlay's colour bar (issue 23): bottom right, near end to far end of the ramp.
TEST(ImageComposeTest, TheDepthOverlayCarriesItsColourBar) {
  FrameImages frame;
  frame.left = cv::Mat(376, 1241, CV_8UC1, cv::Scalar(100));
  frame.gt_depth = cv::Mat(376, 1241, CV_32FC1, cv::Scalar(0));  // no depth: only the bar
  ImageViewOptions options;
  options.overlay = ImageOverlay::kDepth;
  const cv::Mat out = ComposeImage(frame, LabelSet::Load("road13"), options);
  cv::Mat changed;
  cv::cvtColor(out != cv::Scalar(100, 100, 100), changed, cv::COLOR_BGR2GRAY);
  const cv::Rect box = cv::boundingRect(changed);
  EXPECT_GT(box.x, 1241 * 2 / 3 - 20);  // bottom right
  EXPECT_GT(box.y, 376 - 60);
  EXPECT_LE(box.br().x, 1241);
  // Along the bar: the near colour at its left end, the far colour at its right end (a few
  // pixels in: the bar has a white frame, the text's outline reaches past it).
  const int y = box.y + 4;
  const Rgb near = TurboColor(0.0), far = TurboColor(1.0);
  const cv::Vec3b left = out.at<cv::Vec3b>(y, box.x + 6),
                  right = out.at<cv::Vec3b>(y, box.br().x - 7);
  EXPECT_NEAR(left[2], near[0], 40);
  EXPECT_NEAR(right[2], far[0], 40);
  EXPECT_NEAR(right[0], far[2], 40);
}

}  // namespace
}  // namespace semap::ui
