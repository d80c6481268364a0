#include "io/dataset.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "io/image_io.h"
#include "io/kitti.h"
#include "io/project.h"
#include "testing.h"

namespace semap {
namespace {

using testing::ErrorOf;

namespace fs = std::filesystem;
using testing::ScratchDir;
using testing::WriteFile;

const char* kCalib =
    "P0: 718.856 0 607.1928 0 0 718.856 185.2157 0 0 0 1 0\n"
    "P1: 718.856 0 607.1928 -386.1448 0 718.856 185.2157 0 0 0 1 0\n";

// A grayscale KITTI sequence of `frames` 64x32 frames with right images and poses.
fs::path MakeSequence(const fs::path& dir, int frames, int poses) {
  WriteFile(dir / "calib.txt", kCalib);
  cv::Mat image(32, 64, CV_8UC1, cv::Scalar(90));
  std::vector<Pose> trajectory;
  for (int i = 0; i < frames; ++i) {
    char name[16];
    std::snprintf(name, sizeof(name), "%06d.png", i);
    WriteImage(dir / "image_0" / name, image);
    WriteImage(dir / "image_1" / name, image);
  }
  for (int i = 0; i < poses; ++i) {
    Pose p = Pose::Identity();
    p.translation().z() = i;
    trajectory.push_back(p);
  }
  if (poses > 0) WriteKittiPoses(dir / "poses.txt", trajectory);
  return dir;
}

TEST(Dataset, OpensKittiSequenceWithPoses) {
  ScratchDir dir;
  const Dataset d = Dataset::Open(MakeSequence(dir.path(), 3, 3));
  EXPECT_EQ(d.kind(), "kitti");
  EXPECT_EQ(d.size(), 3);
  EXPECT_FALSE(d.is_color());
  EXPECT_EQ(d.image_size(), cv::Size(64, 32));
  EXPECT_EQ(d.num_right_images(), 3);
  EXPECT_NEAR(d.rig().baseline_m, 0.537165, 1e-6);
  ASSERT_TRUE(d.has_poses());
  EXPECT_DOUBLE_EQ(d.poses()[2].translation().z(), 2.0);
  const Frame f = d.LoadFrame(1);
  EXPECT_EQ(f.left.type(), CV_8UC1);
  EXPECT_EQ(f.right.size(), cv::Size(64, 32));
  EXPECT_DOUBLE_EQ(f.timestamp_s, 0.1);
  ASSERT_TRUE(f.world_from_cam.has_value());
}

TEST(Dataset, PoseCountMustMatchFrames) {
  ScratchDir more, fewer;
  EXPECT_NE(ErrorOf([&] {
              Dataset::Open(MakeSequence(more.path(), 2, 3));
            }).find("poses.txt: has 3 poses but the sequence has 2 frames"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              Dataset::Open(MakeSequence(fewer.path(), 3, 2));
            }).find("has 2 poses but the sequence has 3 frames"),
            std::string::npos);
}

TEST(Dataset, NanPoseIsRejected) {
  ScratchDir dir;
  MakeSequence(dir.path(), 2, 0);
  WriteFile(dir / "poses.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 nan 0 1 0 0 0 0 1 0\n");
  EXPECT_NE(
      ErrorOf([&] { Dataset::Open(dir.path()); }).find("poses.txt: line 2: pose contains NaN"),
      std::string::npos);
}

TEST(Dataset, LeftRightSizeMismatch) {
  ScratchDir dir;
  MakeSequence(dir.path(), 2, 0);
  WriteImage(dir / "image_1/000000.png", cv::Mat(30, 64, CV_8UC1, cv::Scalar(1)));
  EXPECT_NE(ErrorOf([&] {
              Dataset::Open(dir.path());
            }).find("000000.png: right image is 64x30 but the left image is 64x32"),
            std::string::npos);
  // A later frame of a different size is caught when it is read.
  MakeSequence(dir.path(), 2, 0);
  WriteImage(dir / "image_0/000001.png", cv::Mat(10, 10, CV_8UC1, cv::Scalar(1)));
  const Dataset d = Dataset::Open(dir.path());
  EXPECT_NE(
      ErrorOf([&] { d.LoadFrame(1); }).find("image is 10x10 but the sequence's images are 64x32"),
      std::string::npos);
}

TEST(Dataset, EmptyFolderAndMalformedCalib) {
  ScratchDir dir;
  EXPECT_NE(ErrorOf([&] { Dataset::Open(dir.path()); }).find("not a dataset"), std::string::npos);
  WriteFile(dir / "calib.txt", kCalib);
  fs::create_directories(dir / "image_0");
  EXPECT_NE(ErrorOf([&] { Dataset::Open(dir.path()); }).find("image_0: empty folder"),
            std::string::npos);
  WriteFile(dir / "calib.txt", "P0: 1 2 3\n");
  EXPECT_NE(ErrorOf([&] { Dataset::Open(dir.path()); }).find("calib.txt: line 1 (P0)"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { Dataset::Open(dir / "nothing"); }).find("no such file"),
            std::string::npos);
}

TEST(Dataset, TruncatedFrameIsAnErrorNotACrash) {
  ScratchDir dir;
  MakeSequence(dir.path(), 2, 0);
  const std::string bytes = testing::ReadFile(dir / "image_0/000001.png");
  WriteFile(dir / "image_0/000001.png", bytes.substr(0, bytes.size() / 2));
  const Dataset d = Dataset::Open(dir.path());
  EXPECT_NE(ErrorOf([&] { d.LoadFrame(1); }).find("000001.png: truncated"), std::string::npos);
}

TEST(Dataset, OpeningALongSequenceReadsNoImages) {
  // 4,500 frames of which only the first is a decodable image: Open() must not look at the
  // others (it reads the first image's header for the size).
  ScratchDir dir;
  WriteFile(dir / "calib.txt", kCalib);
  WriteImage(dir / "image_0/000000.png", cv::Mat(32, 64, CV_8UC1, cv::Scalar(1)));
  for (int i = 1; i < 4500; ++i) {
    char name[16];
    std::snprintf(name, sizeof(name), "%06d.png", i);
    WriteFile(dir / "image_0" / name, "x");
  }
  const Dataset d = Dataset::Open(dir.path());
  EXPECT_EQ(d.size(), 4500);
  EXPECT_EQ(d.num_right_images(), 0);
  EXPECT_THROW(d.LoadFrame(4499), Error);
}

TEST(Dataset, RootWithSequencesAndStandardPoses) {
  ScratchDir dir;
  MakeSequence(dir / "sequences/07", 2, 0);
  std::vector<Pose> poses(2, Pose::Identity());
  WriteKittiPoses(dir / "poses/07.txt", poses);
  const Dataset d = Dataset::Open(dir.path());
  EXPECT_TRUE(d.has_poses());
  EXPECT_EQ(d.poses_path()->filename(), "07.txt");
  MakeSequence(dir / "sequences/08", 1, 0);
  EXPECT_NE(ErrorOf([&] { Dataset::Open(dir.path()); }).find("holds 2 sequences"),
            std::string::npos);
}

TEST(Dataset, Manifest) {
  ScratchDir dir;
  WriteImage(dir / "l0.png", cv::Mat(20, 30, CV_8UC3, cv::Scalar(1, 2, 3)));
  WriteImage(dir / "r0.png", cv::Mat(20, 30, CV_8UC3, cv::Scalar(1, 2, 3)));
  WriteFile(dir / "dataset.json", R"({"format":"semap-dataset","version":1,
    "intrinsics":{"fx":500,"cx":15,"cy":10},"baseline_m":0.3,
    "frames":[{"left":"l0.png","right":"r0.png","time":1.5}]})");
  const Dataset d = Dataset::Open(dir.path());
  EXPECT_EQ(d.kind(), "manifest");
  EXPECT_TRUE(d.is_color());
  EXPECT_DOUBLE_EQ(d.rig().left.fy, 500);
  EXPECT_DOUBLE_EQ(d.timestamps()[0], 1.5);
  EXPECT_EQ(d.LoadFrame(0).right.type(), CV_8UC3);
  WriteFile(dir / "dataset.json", R"({"format":"semap-dataset","version":1,
    "intrinsics":{"fx":500,"cx":15,"cy":10},"frames":[{"left":"l0.png","right":"r0.png"}]})");
  EXPECT_NE(ErrorOf([&] { Dataset::Open(dir.path()); }).find("baseline_m is missing"),
            std::string::npos);
}

// Values of the wrong JSON type are errors naming the file and the key, not leaked
// nlohmann::type_errors (an internal error, exit 3).
TEST(Dataset, WrongJsonTypesNameTheFileAndTheKey) {
  ScratchDir dir;
  WriteImage(dir / "l0.png", cv::Mat(20, 30, CV_8UC3, cv::Scalar(1, 2, 3)));
  const auto error = [&](const std::string& intrinsics, const std::string& frame) {
    WriteFile(dir / "dataset.json", R"({"format":"semap-dataset","version":1,"intrinsics":)" +
                                        intrinsics + R"(,"frames":[)" + frame + "]}");
    return ErrorOf([&] { Dataset::Open(dir.path()); });
  };
  const std::string fx = error(R"({"fx":[],"cx":15,"cy":10})", R"({"left":"l0.png"})");
  EXPECT_NE(fx.find("dataset.json"), std::string::npos) << fx;
  EXPECT_NE(fx.find("\"intrinsics.fx\" must be a number, got []"), std::string::npos) << fx;
  const std::string left = error(R"({"fx":500,"cx":15,"cy":10})", R"({"left":5})");
  EXPECT_NE(left.find("\"frames[0].left\" must be a string, got 5"), std::string::npos) << left;
  EXPECT_NE(error("null", R"({"left":"l0.png"})").find("intrinsics. is not an object"),
            std::string::npos);
  WriteFile(dir / "dataset.json", R"({"format":"semap-dataset","version":1,"label_set":"nope",
    "intrinsics":{"fx":500,"cx":15,"cy":10},"baseline_m":0.3,"frames":[{"left":"l0.png"}]})");
  const std::string set = ErrorOf([&] { Dataset::Open(dir.path()); });
  EXPECT_NE(set.find("dataset.json: \"label_set\": 'nope' is not one of Semap's"),
            std::string::npos)
      << set;
  // synth.json likewise.
  WriteFile(dir / "synth.json", R"({"format":"semap-synth","version":1,"sequence":5})");
  const std::string synth = ErrorOf([&] { Dataset::Open(dir.path()); });
  EXPECT_NE(synth.find("synth.json"), std::string::npos) << synth;
  EXPECT_NE(synth.find("\"sequence\" must be a string, got 5"), std::string::npos) << synth;
}

TEST(Dataset, RealKittiMini) {
  SEMAP_REQUIRE_SHARED_DATA("kitti-mini/calib.txt");
  const Dataset d = Dataset::Open(testing::SharedDataDir() / "kitti-mini");
  EXPECT_EQ(d.size(), 6);
  EXPECT_EQ(d.image_size(), cv::Size(1241, 376));
  EXPECT_FALSE(d.is_color());
  EXPECT_EQ(d.num_right_images(), 1);
  EXPECT_TRUE(d.frames()[0].right.has_value());
  EXPECT_NEAR(d.rig().baseline_m, 0.537, 0.0005);
  EXPECT_TRUE(d.has_poses());
  EXPECT_TRUE(d.cam_from_velo().has_value());
  EXPECT_TRUE(d.frames()[5].velodyne.has_value());
  const Frame f = d.LoadFrame(0);
  EXPECT_EQ(f.right.size(), f.left.size());
  EXPECT_TRUE(d.LoadFrame(3).right.empty());
}

TEST(Project, ManifestRoundTripAndVersionCheck) {
  ScratchDir dir;
  {
    Project p = Project::OpenOrCreate(dir / "proj");
    p.SetDataset({{"path", "/data/x"}, {"frames", 3}});
    StageRecord r;
    r.key = "abc";
    r.summary = {{"frames", 3}};
    r.outputs = {"depth/000000.pfm"};
    r.seconds = 1.5;
    p.RecordStage("depth", r);
    p.Save();
  }
  const Project p = Project::Open(dir / "proj");
  EXPECT_EQ(p.dataset()["frames"], 3);
  ASSERT_NE(p.FindStage("depth"), nullptr);
  EXPECT_EQ(p.FindStage("depth")->outputs[0], "depth/000000.pfm");
  EXPECT_DOUBLE_EQ(p.FindStage("depth")->seconds, 1.5);
  WriteFile(dir / "proj/manifest.json", R"({"format":"semap-project","version":99})");
  EXPECT_NE(ErrorOf([&] { Project::Open(dir / "proj"); }).find("version 99 is not supported"),
            std::string::npos);
  // Values of the wrong JSON type name the file and the key (they used to leak type_errors).
  const auto manifest_error = [&](const std::string& text) {
    WriteFile(dir / "proj/manifest.json", text);
    return ErrorOf([&] { Project::Open(dir / "proj"); });
  };
  const std::string head = R"({"format":"semap-project","version":1,)";
  EXPECT_NE(
      manifest_error(head + R"("dataset":5})").find("\"dataset\" must be an object, got a number"),
      std::string::npos);
  const std::string key = manifest_error(head + R"("stages":{"depth":{"key":[]}}})");
  EXPECT_NE(key.find("manifest.json: stages.depth.key: expected a string, got an array"),
            std::string::npos)
      << key;
  EXPECT_NE(manifest_error(head + R"("stages":{"depth":{"key":"k","outputs":[null]}}})")
                .find("stages.depth.outputs[0]: expected a string"),
            std::string::npos);
  EXPECT_NE(manifest_error("[]").find("not a Semap project manifest"), std::string::npos);
  EXPECT_NE(manifest_error(R"({"format":"semap-project","version":"1"})").find("version \"1\""),
            std::string::npos);
  WriteFile(dir / "proj/manifest.json", R"({"format":"semap-proj)");
  EXPECT_NE(ErrorOf([&] { Project::Open(dir / "proj"); }).find("not valid JSON"), std::string::npos);
}

}  // namespace
}  // namespace semap
