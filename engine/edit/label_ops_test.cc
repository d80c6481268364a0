#include "edit/label_ops.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "testing.h"

namespace semap {
namespace {

using testing::ErrorOf;

class FixedInputs : public LabelOpInputs {
 public:
  cv::Mat superpixels, prediction;
  const cv::Mat& Superpixels(SuperpixelScale) override { return superpixels; }
  const cv::Mat* Source(const std::string& name) override {
    return name == "prediction" && !prediction.empty() ? &prediction : nullptr;
  }
};

FrameAnnotation Empty(cv::Size size, int void_id) {
  return {cv::Mat(size, CV_8UC1, cv::Scalar(void_id)), cv::Mat(size, CV_16UC1, cv::Scalar(0))};
}

TEST(LabelOps, JsonRoundTripAndTheScriptsShorthand) {
  LabelOp op;
  op.kind = LabelOp::Kind::kTake;
  op.points = {{1, 2}, {3, 4}, {5, 1}};
  op.polygon = true;
  op.source = "gt";
  op.protection = {Protection::Mode::kOnlyClass, 2};
  op.instance = 7;
  const LabelOp back = LabelOp::FromJson(op.ToJson(), "t");
  EXPECT_EQ(back.ToJson(), op.ToJson());
  EXPECT_TRUE(back.polygon);
  EXPECT_EQ(back.protection.label, 2);
  const LabelOp click = LabelOp::FromJson(
      nlohmann::json::parse(
          R"({"op": "superpixel", "x": 120, "y": 200, "scale": "coarse", "label": 3})"),
      "t");
  EXPECT_EQ(click.kind, LabelOp::Kind::kSuperpixel);
  ASSERT_EQ(click.points.size(), 1u);
  EXPECT_EQ(click.points[0], cv::Point2d(120, 200));
  EXPECT_EQ(click.scale, SuperpixelScale::kCoarse);
}

TEST(LabelOps, MalformedOpsNameWhereAndWhat) {
  const LabelSet road = LabelSet::Load("road13");
  const auto error = [&](const char* text) {
    return ErrorOf([&] {
      LabelOp::FromJson(nlohmann::json::parse(text), "frame 0001, op 3")
          .Check({100, 50}, road, "frame 0001, op 3");
    });
  };
  EXPECT_NE(error(R"({"op": "spray"})").find("frame 0001, op 3: unknown op 'spray'"),
            std::string::npos);
  EXPECT_NE(
      error(R"({"op": "brush", "points": [[1, 1]], "label": 40})").find("label 40 is not a class"),
      std::string::npos);
  EXPECT_NE(
      error(R"({"op": "flood", "x": 100, "y": 3, "label": 0})").find("outside the 100x50 image"),
      std::string::npos);
  EXPECT_NE(error(R"({"op": "polygon", "points": [[0, 0], [5, 5]], "label": 0})").find("3 points"),
            std::string::npos);
  EXPECT_NE(error(R"({"op": "brush", "points": [[1, 1]], "radius": 0, "label": 0})").find("radius"),
            std::string::npos);
  EXPECT_NE(
      error(R"({"op": "brush", "points": [[1, 1]], "colour": 2})").find("unknown key \"colour\""),
      std::string::npos);
  EXPECT_EQ(error(R"({"op": "undo"})"), "no error");
}

TEST(LabelOps, EditsGiveCountableClassesTheirInstanceAndEraseGivesVoid) {
  const LabelSet road = LabelSet::Load("road13");  // vehicle (2) is countable, road (0) not
  FixedInputs inputs;
  FrameAnnotation a = Empty({20, 10}, road.void_id());
  LabelOp car;
  car.kind = LabelOp::Kind::kPolygon;
  car.points = {{2, 2}, {8, 2}, {8, 6}, {2, 6}};
  car.label = 2;
  car.instance = 4;
  LabelEdit edit = ComputeEdit(a, car, road, inputs);
  EXPECT_EQ(edit.labels.pixels(), 24u);  // 6 x 4 by the top-left rule
  EXPECT_EQ(edit.instances.pixels(), 24u);
  edit.labels.Apply(a.labels);
  edit.instances.Apply(a.instances);
  EXPECT_EQ(a.instances.at<uint16_t>(3, 3), 4);
  // Road over part of the car: the instance goes with the class.
  LabelOp road_brush;
  road_brush.kind = LabelOp::Kind::kBrush;
  road_brush.points = {{2, 2}};
  road_brush.radius = 1;
  road_brush.label = 0;
  road_brush.instance = 4;
  edit = ComputeEdit(a, road_brush, road, inputs);
  edit.labels.Apply(a.labels);
  edit.instances.Apply(a.instances);
  EXPECT_EQ(a.labels.at<uint8_t>(2, 2), 0);
  EXPECT_EQ(a.instances.at<uint16_t>(2, 2), 0);
  EXPECT_EQ(a.instances.at<uint16_t>(2, 3), 0);  // (3, 2) is 1 from the dab: road too
  LabelOp erase = road_brush;
  erase.kind = LabelOp::Kind::kErase;
  erase.points = {{5, 4}};
  edit = ComputeEdit(a, erase, road, inputs);
  edit.labels.Apply(a.labels);
  EXPECT_EQ(a.labels.at<uint8_t>(4, 5), road.void_id());
  // Take from a source the frame lacks is an error; with one, its labels are copied.
  LabelOp take = road_brush;
  take.kind = LabelOp::Kind::kTake;
  take.points = {{15, 5}};
  take.radius = 2;
  EXPECT_NE(ErrorOf([&] { ComputeEdit(a, take, road, inputs); }).find("no prediction"),
            std::string::npos);
  inputs.prediction = cv::Mat(10, 20, CV_8UC1, cv::Scalar(5));
  edit = ComputeEdit(a, take, road, inputs);
  edit.labels.Apply(a.labels);
  EXPECT_EQ(a.labels.at<uint8_t>(5, 15), 5);
  EXPECT_EQ(static_cast<int>(edit.labels.pixels()), cv::countNonZero(a.labels == 5));
}

TEST(LabelOps, AnnotationSuperpixelsAreDeterministicAndCoarsenWithTheScale) {
  cv::Mat image(120, 200, CV_8UC3);
  cv::randu(image, 0, 255);
  std::array<int, 3> counts{};
  for (int s = 0; s < 3; ++s) {
    const auto scale = static_cast<SuperpixelScale>(s);
    const Superpixels a = ComputeSuperpixels(image, AnnotationSuperpixelOptions(scale));
    const Superpixels b = ComputeSuperpixels(image, AnnotationSuperpixelOptions(scale));
    EXPECT_EQ(cv::countNonZero(a.labels != b.labels), 0) << SuperpixelScaleName(scale);
    counts[s] = a.count;
  }
  EXPECT_GT(counts[0], counts[1]);
  EXPECT_GT(counts[1], counts[2]);
}

}  // namespace
}  // namespace semap
