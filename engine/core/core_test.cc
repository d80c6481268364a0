#include <gtest/gtest.h>

#include "core/camera.h"
#include "core/error.h"
#include "core/label_set.h"
#include "core/progress.h"
#include "testing.h"

namespace semap {
namespace {

Mat34 KittiP(double fx, double cx, double cy, double tx) {
  Mat34 p;
  p << fx, 0, cx, tx, 0, fx, cy, 0, 0, 0, 1, 0;
  return p;
}

TEST(StereoRig, BaselineFromKittiProjections) {
  // KITTI 00 P0/P1: P1(0,3) = -fx * 0.5372 m.
  const StereoRig rig = StereoRig::FromKittiProjections(
      KittiP(718.856, 607.1928, 185.2157, 0), KittiP(718.856, 607.1928, 185.2157, -386.1448), 1241,
      376, "calib.txt");
  EXPECT_NEAR(rig.baseline_m, 0.537165, 1e-6);
  EXPECT_NEAR(rig.DepthFromDisparity(rig.DisparityFromDepth(12.5)), 12.5, 1e-12);
  EXPECT_TRUE(rig.reference_from_left.isApprox(Pose::Identity()));
}

TEST(StereoRig, ColourCamerasAreOffsetFromCam0) {
  // P2(0,3) = fx * 0.06 m: cam2 sits 6 cm to the left of cam0's origin in cam2 coordinates.
  const StereoRig rig = StereoRig::FromKittiProjections(KittiP(700, 600, 180, 700 * 0.06),
                                                        KittiP(700, 600, 180, 700 * (0.06 - 0.54)),
                                                        1241, 376, "calib.txt");
  EXPECT_NEAR(rig.baseline_m, 0.54, 1e-12);
  EXPECT_NEAR(rig.reference_from_left.translation().x(), -0.06, 1e-12);
}

TEST(StereoRig, RejectsNonRectifiedOrMirroredPairs) {
  EXPECT_THROW(StereoRig::FromKittiProjections(KittiP(700, 600, 180, 0), KittiP(700, 600, 180, 100),
                                               100, 100, "c"),
               Error);
  EXPECT_THROW(StereoRig::FromKittiProjections(KittiP(700, 600, 180, 0),
                                               KittiP(710, 600, 180, -100), 100, 100, "c"),
               Error);
  EXPECT_THROW(StereoRig::FromKittiProjections(KittiP(-1, 600, 180, 0), KittiP(-1, 600, 180, 100),
                                               100, 100, "c"),
               Error);
}

TEST(Pose, ValidityAndPathLength) {
  Mat34 m = Mat34::Zero();
  m.leftCols<3>() = Mat3::Identity();
  EXPECT_TRUE(IsValidPose(m));
  m(1, 3) = std::nan("");
  EXPECT_FALSE(IsValidPose(m));
  m(1, 3) = 0;
  m(0, 0) = 2;
  EXPECT_FALSE(IsValidPose(m));
  std::vector<Pose> poses(3, Pose::Identity());
  poses[1].translation() = Vec3(3, 4, 0);
  poses[2].translation() = Vec3(3, 4, 10);
  EXPECT_DOUBLE_EQ(PathLength(poses), 15.0);
}

TEST(LabelSet, ShippedSetsLoad) {
  const LabelSet road = LabelSet::Load("road13");
  EXPECT_EQ(road.num_classes(), 13);
  EXPECT_EQ(road.void_id(), 255);
  EXPECT_EQ(road.IdOfOrThrow("street-signage"), 12);
  const LabelSet camvid = LabelSet::Load("camvid11");
  EXPECT_EQ(camvid.num_classes(), 11);
  EXPECT_EQ(camvid.void_id(), 11);
  // ../shared/data/camvid/README.md: 4 Pavement (60,40,222), 8 Car (64,0,128).
  EXPECT_EQ(camvid.at(4).color, (Rgb{60, 40, 222}));
  EXPECT_EQ(camvid.at(8).color, (Rgb{64, 0, 128}));
  EXPECT_EQ(LabelSet::Load("kitti10").num_classes(), 10);
  EXPECT_EQ(LabelSet::Load("object4").num_classes(), 4);
  EXPECT_THROW(LabelSet::Load("no-such-set"), Error);
}

TEST(LabelMapping, MapsByNameAndSendsUnmappedToVoid) {
  const LabelSet camvid = LabelSet::Load("camvid11");
  const LabelSet road = LabelSet::Load("road13");
  const LabelSet object4 = LabelSet::Load("object4");
  const LabelMapping to_road = LabelMapping::Load(camvid, road);
  EXPECT_EQ(to_road.Map(camvid.IdOfOrThrow("car")), road.IdOfOrThrow("vehicle"));
  EXPECT_EQ(to_road.Map(camvid.void_id()), road.void_id());
  const LabelMapping to_objects = LabelMapping::Load(road, object4);
  EXPECT_EQ(to_objects.Map(road.IdOfOrThrow("pavement")), object4.IdOfOrThrow("ground"));
  EXPECT_EQ(to_objects.Map(road.IdOfOrThrow("post-pole")), object4.IdOfOrThrow("object"));
  EXPECT_EQ(to_objects.Map(road.IdOfOrThrow("sky")), object4.void_id());
  // Composition road13 -> kitti10 -> object4 agrees with the direct mapping.
  const LabelSet kitti = LabelSet::Load("kitti10");
  const LabelMapping a = LabelMapping::Load(road, kitti), b = LabelMapping::Load(kitti, object4);
  for (int id = 0; id < road.num_classes(); ++id) {
    EXPECT_EQ(b.Map(a.Map(id)), to_objects.Map(id)) << road.at(id).name;
  }
  cv::Mat labels(1, 2, CV_8UC1);
  labels.at<uint8_t>(0) = camvid.IdOfOrThrow("sky");
  labels.at<uint8_t>(1) = 200;  // not a camvid id
  const cv::Mat mapped = to_road.Apply(labels);
  EXPECT_EQ(mapped.at<uint8_t>(0), road.IdOfOrThrow("sky"));
  EXPECT_EQ(mapped.at<uint8_t>(1), road.void_id());
}

TEST(LabelSet, MalformedFilesNameTheProblem) {
  testing::ScratchDir dir;
  auto expect_error = [&](const std::string& json, const std::string& fragment) {
    testing::WriteFile(dir / "set.json", json);
    try {
      LabelSet::FromFile(dir / "set.json");
      ADD_FAILURE() << "no error for " << json;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("set.json"), std::string::npos) << e.what();
    }
  };
  const std::string head = R"({"format":"semap-labelset","version":1,"name":"t","labels":)";
  expect_error("{", "not valid JSON");
  expect_error(head + R"([{"id":1,"name":"a","color":[1,2,3]}]})", "without gaps");
  expect_error(head + R"([{"id":0,"name":"a","color":[1,2]}]})", "3 values");
  expect_error(
      head + R"([{"id":0,"name":"a","color":[1,2,3]},{"id":1,"name":"a","color":[4,5,6]}]})",
      "duplicate");
}

TEST(Progress, CancelStopsTheNextAdvance) {
  int events = 0;
  Progress progress([&](const ProgressEvent&) { ++events; });
  progress.BeginStage("work", 10);
  progress.Advance();
  progress.Cancel();
  EXPECT_THROW(progress.Advance(), Cancelled);
  EXPECT_EQ(events, 3);  // begin, two advances (the second reports, then throws)
}

TEST(Check, ThrowsInternalErrorWithContext) {
#ifndef SEMAP_DEBUG_CHECKS
  try {
    SEMAP_CHECK(1 + 1 == 3) << "arithmetic " << 42;
    FAIL();
  } catch (const InternalError& e) {
    EXPECT_NE(std::string(e.what()).find("arithmetic 42"), std::string::npos);
  }
#else
  GTEST_SKIP() << "SEMAP_CHECK aborts in debug-check builds";
#endif
}

}  // namespace
}  // namespace semap
