#include "eval/label_metrics.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "core/error.h"
#include "testing.h"

namespace semap {
namespace {

// camvid11: classes 0..10 (0 sky, 1 building, 2 pole, 3 road, ...), void id 11.
const LabelSet& Camvid() {
  static const LabelSet set = LabelSet::Load("camvid11");
  return set;
}

TEST(ConfusionMatrix, CountsAndScoresMatchHandComputation) {
  // gt:   sky sky sky road road void
  // pred: sky sky road road car  sky   (the void pixel is not evaluated)
  const cv::Mat gt = (cv::Mat_<uint8_t>(1, 6) << 0, 0, 0, 3, 3, 11);
  const cv::Mat pred = (cv::Mat_<uint8_t>(1, 6) << 0, 0, 3, 3, 8, 0);
  ConfusionMatrix m(Camvid());
  m.Add(gt, pred, "f0");
  EXPECT_EQ(m.count(0, 0), 2);
  EXPECT_EQ(m.count(0, 3), 1);
  EXPECT_EQ(m.count(3, 3), 1);
  EXPECT_EQ(m.count(3, 8), 1);
  const auto per_class = m.PerClass();
  const ClassLabelMetrics& sky = per_class[0];
  EXPECT_EQ(sky.gt_pixels, 3);
  EXPECT_EQ(sky.predicted_pixels, 2);
  EXPECT_DOUBLE_EQ(*sky.recall, 2.0 / 3);
  EXPECT_DOUBLE_EQ(*sky.precision, 1.0);
  EXPECT_DOUBLE_EQ(*sky.iou, 2.0 / 3);
  const ClassLabelMetrics& road = per_class[3];
  EXPECT_DOUBLE_EQ(*road.recall, 0.5);
  EXPECT_DOUBLE_EQ(*road.precision, 0.5);
  EXPECT_DOUBLE_EQ(*road.iou, 1.0 / 3);  // tp 1, fn 1 (car), fp 1 (sky pixel)
  const ClassLabelMetrics& car = per_class[8];
  EXPECT_FALSE(car.recall.has_value());  // never true: recall undefined
  EXPECT_DOUBLE_EQ(*car.precision, 0.0);
  EXPECT_DOUBLE_EQ(*car.iou, 0.0);
  EXPECT_FALSE(per_class[1].iou.has_value());  // building: absent from both

  const LabelMetricsSummary s = m.Summary();
  EXPECT_EQ(s.pixels, 5);
  EXPECT_DOUBLE_EQ(s.global_accuracy, 3.0 / 5);
  EXPECT_EQ(s.recall_classes, 2);  // sky, road
  EXPECT_DOUBLE_EQ(s.class_average_recall, (2.0 / 3 + 0.5) / 2);
  EXPECT_EQ(s.iou_classes, 3);  // sky, road, car
  EXPECT_DOUBLE_EQ(s.mean_iou, (2.0 / 3 + 1.0 / 3 + 0.0) / 3);
}

TEST(ConfusionMatrix, UnlabelledPredictionsAreMissesButNoFalsePositives) {
  const cv::Mat gt = (cv::Mat_<uint8_t>(1, 4) << 3, 3, 3, 3);
  const cv::Mat pred = (cv::Mat_<uint8_t>(1, 4) << 3, 11, 200, 3);  // void and a stray id
  ConfusionMatrix m(Camvid());
  m.Add(gt, pred, "f");
  EXPECT_EQ(m.count(3, m.num_classes()), 2);
  const ClassLabelMetrics road = m.PerClass()[3];
  EXPECT_DOUBLE_EQ(*road.recall, 0.5);
  EXPECT_DOUBLE_EQ(*road.precision, 1.0);
  EXPECT_EQ(m.Summary().unlabelled, 2);
}

TEST(ConfusionMatrix, PoolsOverFramesAndMerges) {
  const cv::Mat a = (cv::Mat_<uint8_t>(1, 2) << 0, 0);
  const cv::Mat b = (cv::Mat_<uint8_t>(1, 2) << 0, 1);
  ConfusionMatrix m(Camvid()), other(Camvid());
  m.Add(a, a, "a");
  other.Add(a, b, "b");
  m.Merge(other);
  EXPECT_EQ(m.count(0, 0), 3);
  EXPECT_EQ(m.count(0, 1), 1);
  EXPECT_EQ(m.frames(), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(m.Summary().frames, 2);
}

TEST(ConfusionMatrix, WideIndexTypesAgreeWithBytes) {
  cv::Mat gt(37, 53, CV_8UC1), pred(37, 53, CV_8UC1);
  cv::RNG rng(7);
  rng.fill(gt, cv::RNG::UNIFORM, 0, 12);    // includes the void id 11
  rng.fill(pred, cv::RNG::UNIFORM, 0, 14);  // includes ids outside the set
  ConfusionMatrix bytes(Camvid()), wide(Camvid());
  bytes.Add(gt, pred, "bytes");
  cv::Mat gt16, pred32;
  gt.convertTo(gt16, CV_16U);
  pred.convertTo(pred32, CV_32S);
  wide.Add(gt16, pred32, "wide");
  for (int g = 0; g < bytes.num_classes(); ++g) {
    for (int p = 0; p <= bytes.num_classes(); ++p) EXPECT_EQ(bytes.count(g, p), wide.count(g, p));
  }
  EXPECT_EQ(bytes.Summary().pixels, cv::countNonZero(gt != 11));
}

TEST(ConfusionMatrix, BadInputNamesTheFrame) {
  ConfusionMatrix m(Camvid());
  const cv::Mat small(4, 4, CV_8UC1, cv::Scalar(0)), big(4, 5, CV_8UC1, cv::Scalar(0));
  EXPECT_EQ(testing::ErrorOf([&] { m.Add(small, big, "seq/0007.png"); }),
            "seq/0007.png: ground truth is 4x4 but the prediction is 5x4");
  cv::Mat bad = small.clone();
  bad.at<uint8_t>(2, 3) = 12;
  EXPECT_EQ(testing::ErrorOf([&] { m.Add(bad, small, "x.png"); }),
            "x.png: ground-truth pixel (x=3, y=2) has label id 12, neither a class nor the void "
            "label of label set 'camvid11'");
  cv::Mat bad16;
  bad.convertTo(bad16, CV_16U);
  EXPECT_NE(testing::ErrorOf([&] { m.Add(bad16, small, "y.png"); }).find("(x=3, y=2)"),
            std::string::npos);
  const cv::Mat color(4, 4, CV_8UC3, cv::Scalar(0, 0, 0));
  EXPECT_NE(testing::ErrorOf([&] { m.Add(small, color, "z.png"); }).find("single-channel"),
            std::string::npos);
  EXPECT_TRUE(m.frames().empty());  // failed frames are not recorded
}

TEST(ConfusionMatrix, JsonAndTable) {
  const cv::Mat gt = (cv::Mat_<uint8_t>(1, 3) << 0, 3, 11);
  ConfusionMatrix m(Camvid());
  m.Add(gt, gt, "0001TP_008550");
  const nlohmann::json j = m.ToJson();
  EXPECT_EQ(j["label_set"], "camvid11");
  EXPECT_EQ(j["void_id"], 11);
  EXPECT_EQ(j["matrix"]["counts"].size(), 11u);
  EXPECT_EQ(j["matrix"]["counts"][0].size(), 12u);
  EXPECT_EQ(j["matrix"]["columns"].back(), "unlabelled");
  EXPECT_EQ(j["per_class"]["road"]["iou"], 1.0);
  EXPECT_TRUE(j["per_class"]["car"]["iou"].is_null());
  EXPECT_EQ(j["summary"]["mean_iou"], 1.0);
  EXPECT_EQ(j["summary"]["iou_classes"], 2);
  EXPECT_EQ(j["frames"], nlohmann::json::array({"0001TP_008550"}));
  const std::string table = m.ToTable();
  EXPECT_NE(table.find("road                        1    100.0      100.0   100.0"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("mean IoU 100.00 %"), std::string::npos) << table;
}

}  // namespace
}  // namespace semap
