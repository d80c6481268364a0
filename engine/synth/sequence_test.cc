#include "synth/sequence.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "core/error.h"
#include "io/image_io.h"
#include "io/kitti.h"
#include "io/label_image.h"
#include "io/pfm.h"
#include "io/ply.h"
#include "testing.h"

namespace semap {
namespace {

using testing::ErrorOf;

namespace fs = std::filesystem;
using testing::ReadFile;
using testing::ScratchDir;

/// A few frames at a quarter of the KITTI size, so that tests stay fast.
SynthOptions SmallOptions() {
  SynthOptions options;
  options.frames = 3;
  options.ShrinkImages(4);
  return options;
}

std::vector<fs::path> FilesUnder(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file()) files.push_back(fs::relative(entry.path(), dir));
  }
  std::sort(files.begin(), files.end());
  return files;
}

void ExpectPosesNear(const std::vector<Pose>& a, const std::vector<Pose>& b, double tolerance) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_LT((a[i].matrix() - b[i].matrix()).cwiseAbs().maxCoeff(), tolerance) << "pose " << i;
  }
}

TEST(SynthSequence, WritesTheDocumentedLayout) {
  ScratchDir dir;
  SynthOptions options = SmallOptions();
  options.moving_vehicles = true;
  const SynthSummary summary = WriteSynthSequence(options, dir.path(), NullProgress());
  EXPECT_EQ(summary.frames, 3);
  EXPECT_NEAR(summary.path_length_m, 2 * 0.8, 1e-6);
  EXPECT_GT(summary.world_faces, 10000u);
  EXPECT_NE(summary.BriefReport().find("3 stereo frames"), std::string::npos);

  const nlohmann::json manifest = nlohmann::json::parse(ReadFile(dir / "synth.json"));
  EXPECT_EQ(manifest["format"], "semap-synth");
  EXPECT_EQ(manifest["version"], 1);
  EXPECT_EQ(manifest["frames"], 3);
  EXPECT_EQ(manifest["label_set"], "road13");
  EXPECT_EQ(manifest["sequence"], "sequences/00");
  EXPECT_EQ(manifest["options"]["width"], 310);
  const fs::path seq = dir / "sequences/00";
  for (const char* sub : {"image_2", "image_3", "gt_labels", "gt_labels_color", "gt_instances"}) {
    for (int i = 0; i < 3; ++i) {
      char name[16];
      std::snprintf(name, sizeof(name), "%06d.png", i);
      EXPECT_TRUE(fs::exists(seq / sub / name)) << sub << "/" << name;
    }
  }
  EXPECT_TRUE(fs::exists(seq / "gt_depth/000002.pfm"));
  const KittiCalib calib = ReadKittiCalib(seq / "calib.txt");
  const StereoRig rig = StereoRig::FromKittiProjections(
      calib.projections.at("P2"), calib.projections.at("P3"), 310, 94, "calib");
  EXPECT_NEAR(rig.baseline_m, 0.54, 1e-6);
  EXPECT_NEAR(rig.left.fx, 718.856 / 4, 1e-4);
  EXPECT_TRUE(calib.velo_to_cam.has_value());
  EXPECT_EQ(ReadKittiTimes(seq / "times.txt").size(), 3u);
  EXPECT_TRUE(ReadKittiPoses(dir / "poses/00.txt").front().isApprox(Pose::Identity()));
  const TriangleMesh mesh = ReadPlyMesh(dir / "world/world_mesh.ply");
  EXPECT_EQ(mesh.num_faces(), summary.world_faces);
  EXPECT_EQ(mesh.face_labels.size(), mesh.num_faces());
  const nlohmann::json instances = nlohmann::json::parse(ReadFile(dir / "world/instances.json"));
  ASSERT_FALSE(instances["instances"].empty());
  EXPECT_EQ(instances["instances"][0]["id"], 1);
  bool moving = false;
  for (const auto& item : instances["instances"]) moving |= item["kind"] == "moving_car";
  EXPECT_TRUE(moving);
}

TEST(SynthSequence, SameSeedGivesIdenticalBytesAndAnotherSeedDifferentOnes) {
  ScratchDir a, b, c;
  SynthOptions options = SmallOptions();
  options.frames = 2;
  options.moving_vehicles = true;
  options.exposure_changes = true;
  WriteSynthSequence(options, a.path(), NullProgress());
  WriteSynthSequence(options, b.path(), NullProgress());
  const auto files = FilesUnder(a.path());
  ASSERT_EQ(files, FilesUnder(b.path()));
  ASSERT_GT(files.size(), 15u);
  for (const fs::path& file : files) {
    EXPECT_EQ(ReadFile(a / file.string()), ReadFile(b / file.string())) << file;
  }
  options.seed = 2;
  WriteSynthSequence(options, c.path(), NullProgress());
  for (const char* file : {"sequences/00/image_2/000000.png", "sequences/00/gt_labels/000001.png",
                           "world/world_mesh.ply"}) {
    EXPECT_NE(ReadFile(a / file), ReadFile(c / file)) << file;
  }
}

TEST(SynthSequence, GroundTruthRoundTripsThroughTheReaders) {
  ScratchDir dir;
  const SynthOptions options = SmallOptions();
  WriteSynthSequence(options, dir.path(), NullProgress());
  const SynthSequence sequence(options);
  const SynthSequence::StereoFrame frame = sequence.Render(1);
  const LabelSet labels = LabelSet::Load("road13");
  const fs::path seq = dir / "sequences/00";
  const cv::Mat ids = ReadLabelIndexImage(seq / "gt_labels/000001.png", labels);
  EXPECT_EQ(cv::norm(ids, frame.left.labels, cv::NORM_INF), 0);
  const cv::Mat from_colors = ReadLabelColorImage(seq / "gt_labels_color/000001.png", labels);
  EXPECT_EQ(cv::norm(from_colors, frame.left.labels, cv::NORM_INF), 0);
  const cv::Mat instances = ReadImage(seq / "gt_instances/000001.png");
  ASSERT_EQ(instances.type(), CV_16UC1);
  EXPECT_EQ(cv::norm(instances, frame.left.instances, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(ReadPfm(seq / "gt_depth/000001.pfm"), frame.left.depth, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(ReadImage(seq / "image_3/000001.png"), frame.right.color, cv::NORM_INF), 0);
  // Sky has depth 0, everything else a positive depth; several classes are in view.
  const uint8_t sky = labels.IdOfOrThrow("sky");
  int classes_seen = 0;
  std::vector<bool> seen(labels.num_classes(), false);
  for (int v = 0; v < ids.rows; ++v) {
    for (int u = 0; u < ids.cols; ++u) {
      const uint8_t id = ids.at<uint8_t>(v, u);
      EXPECT_EQ(id == sky, frame.left.depth.at<float>(v, u) == 0.0f);
      if (!seen[id]) ++classes_seen, seen[id] = true;
    }
  }
  EXPECT_GE(classes_seen, 6);
}

TEST(SynthSequence, TrajectoryFileIsReproduced) {
  // A small hand-made trajectory: a gentle right curve climbing 2 % (0.6 m over 30 m).
  ScratchDir dir;
  std::vector<Pose> poses;
  constexpr double kClimb = 0.02;
  for (int i = 0; i < 30; ++i) {
    const double heading = 0.005 * i;
    Pose pose = Pose::Identity();
    pose.linear() = Eigen::AngleAxisd(heading, Vec3::UnitY()).toRotationMatrix();
    pose.translation() = Vec3(0.0025 * i * i, -kClimb * i, 1.0 * i);
    poses.push_back(pose);
  }
  WriteKittiPoses(dir / "input.txt", poses);
  SynthOptions options = SmallOptions();
  options.frames = 50;  // more than the file has: limited to its 30 poses
  options.trajectory = dir / "input.txt";
  const SynthSummary summary = WriteSynthSequence(options, dir / "out", NullProgress());
  EXPECT_EQ(summary.frames, 30);
  ExpectPosesNear(ReadKittiPoses(dir / "out/poses/00.txt"), ReadKittiPoses(dir / "input.txt"),
                  1e-6);
  // The road follows the climb, 1.65 m below the camera path: the road point seen near the
  // bottom of the image centre column is 1.65 m below the path's height at that place.
  const SynthSequence sequence(options);
  for (const int i : {10, 20}) {
    const cv::Mat depth = sequence.Render(i).left.depth;
    const int v = options.height - 3, u = static_cast<int>(options.cx);
    const double z = depth.at<float>(v, u);
    const Vec3 point = sequence.WorldFromLeft(i) * Vec3((u - options.cx) / options.fx * z,
                                                        (v - options.cy) / options.fx * z, z);
    EXPECT_NEAR(point.y(), -kClimb * point.z() + 1.65, 0.02) << "frame " << i;
  }
}

TEST(SynthSequence, KittiTrajectoryIsReproduced) {
  SEMAP_REQUIRE_SHARED_DATA("kitti00-poses/00.txt");
  ScratchDir dir;
  SynthOptions options = SmallOptions();
  options.trajectory = testing::SharedDataDir() / "kitti00-poses/00.txt";
  WriteSynthSequence(options, dir.path(), NullProgress());
  std::vector<Pose> input = ReadKittiPoses(*options.trajectory);
  input.resize(3);
  ExpectPosesNear(ReadKittiPoses(dir / "poses/00.txt"), input, 1e-6);
}

TEST(SynthOptions, CheckRejectsBadOptions) {
  EXPECT_NO_THROW(SynthOptions().Check());
  const auto error_with = [](const std::function<void(SynthOptions&)>& change) {
    SynthOptions options;
    change(options);
    return ErrorOf([&] { options.Check(); });
  };
  EXPECT_NE(error_with([](SynthOptions& o) { o.frames = 0; }).find("frames"), std::string::npos);
  EXPECT_NE(error_with([](SynthOptions& o) { o.fx = -1; }).find("fx"), std::string::npos);
  EXPECT_NE(error_with([](SynthOptions& o) { o.width = 4; }).find("image size"), std::string::npos);
  EXPECT_NE(error_with([](SynthOptions& o) { o.baseline_m = 0; }).find("baseline_m"),
            std::string::npos);
  EXPECT_NE(error_with([](SynthOptions& o) { o.sensor_noise_sigma = -1; }).find("noise"),
            std::string::npos);
  EXPECT_NE(error_with([](SynthOptions& o) { o.frame_rate_hz = 0; }).find("frame_rate_hz"),
            std::string::npos);
  EXPECT_NE(error_with([](SynthOptions& o) { o.png_compression = 12; }).find("png_compression"),
            std::string::npos);
  EXPECT_NE(error_with([](SynthOptions& o) {
              o.trajectory = "/nonexistent/poses.txt";
            }).find("does not exist"),
            std::string::npos);
  EXPECT_NE(error_with([](SynthOptions& o) { o.world.tree_density = -0.1; }).find("tree_density"),
            std::string::npos);
  ScratchDir dir;
  SynthOptions bad;
  bad.frames = -3;
  EXPECT_THROW(WriteSynthSequence(bad, dir.path(), NullProgress()), Error);
}

TEST(SynthSequence, ProgressCountsFramesAndCancelStopsTheRun) {
  ScratchDir dir;
  Progress* self = nullptr;
  int64_t done = 0, total = 0;
  Progress progress([&](const ProgressEvent& event) {
    if (event.stage != "synth") return;
    done = event.done;
    total = event.total;
    if (event.done == 1) self->Cancel();
  });
  self = &progress;
  EXPECT_THROW(WriteSynthSequence(SmallOptions(), dir.path(), progress), Cancelled);
  EXPECT_EQ(done, 1);
  EXPECT_EQ(total, 3);
  EXPECT_TRUE(fs::exists(dir / "sequences/00/image_2/000000.png"));
  EXPECT_FALSE(fs::exists(dir / "synth.json"));  // an incomplete sequence has no manifest
}

// `semap synth --width 640 --height 192` kept KITTI's full-size camera, so the smaller images
// were the top-left corner of the view (the sky, no road: an empty ground map). Resizing
// scales the camera with the image.
TEST(SynthSequence, ResizingScalesTheCameraWithTheImage) {
  SynthOptions options;
  const PinholeCamera full = options.Camera();
  options.Resize(620, 188);
  const PinholeCamera half = options.Camera();
  EXPECT_EQ(half.width, 620);
  EXPECT_EQ(half.height, 188);
  EXPECT_NEAR(half.fx, full.fx * 620 / 1241, 1e-9);
  EXPECT_NEAR(half.cx / half.width, full.cx / full.width, 1e-12);  // the same view
  EXPECT_NEAR(half.cy / half.height, full.cy / full.height, 1e-12);
  EXPECT_THROW(options.Resize(8, 188), Error);
}

}  // namespace
}  // namespace semap
