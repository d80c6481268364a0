// Scene edits of a synthetic street re-rendered with exact ground truth (synth/scene_edit.h):
// a moved car is where its moved model projects, the pixels it left show exactly what is
// behind it, and the same edits give byte-identical datasets.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "io/atomic_file.h"
#include "semantic3d/face_buffer.h"
#include "small_street.h"
#include "synth/sequence.h"
#include "testing.h"

namespace semap {
namespace {
namespace fs = std::filesystem;

constexpr int kFrames = 20;

// The parked car with the most pixels in the middle frame, and its pixel count there.
uint32_t BiggestParkedCar(const SynthSequence& sequence, int frame) {
  const cv::Mat ids = sequence.Render(frame).left.instances;
  uint32_t best = 0;
  int most = 0;
  for (const synth::PlacedObject& o : sequence.world().objects) {
    const int n = cv::countNonZero(ids == o.instance);
    if (n > most) most = n, best = o.instance;
  }
  return best;
}

SceneEdits Edits(const std::string& list) {
  return SceneEdits::FromJson(
      nlohmann::json::parse(R"({"format": "semap-scene-edits", "version": 1, "edits": [)" + list +
                            "]}"),
      "test");
}

class SceneEditSynthTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    base_ = new SynthOptions(testing::SmallStreetOptions(kFrames));
    const SynthSequence sequence(*base_);
    car_ = BiggestParkedCar(sequence, kFrames / 2);
    // Another parked car, the one after it.
    for (const synth::PlacedObject& o : sequence.world().objects) {
      if (o.instance > car_ && other_ == 0) other_ = o.instance;
    }
    ASSERT_GT(other_, 0u);
  }
  static void TearDownTestSuite() { delete base_; }

  // Three edits: the car moved 1.8 m towards the lane centre and turned by 20 degrees, another
  // car deleted, a sedan inserted in the opposite lane 12 m ahead of the middle frame.
  static SynthOptions Edited(const std::string& first) {
    SynthOptions options = *base_;
    const SynthSequence sequence(options);
    const Eigen::Vector3d ahead =
        sequence.WorldFromLeft(kFrames / 2) * Eigen::Vector3d(-3.5, 0, 12);
    options.edits = Edits(first + R"(, {"op": "delete", "instance": )" + std::to_string(other_) +
                          R"(}, {"op": "insert", "model": "sedan", "color": [40, 60, 160],
                          "position": [)" +
                          std::to_string(ahead.x()) + ", 0, " + std::to_string(ahead.z()) + "]}");
    return options;
  }
  static std::string Move() {
    return R"({"op": "move", "instance": )" + std::to_string(car_) +
           R"(, "translate": [-1.8, 0, 0], "rotate_deg": 20})";
  }

  static SynthOptions* base_;
  static uint32_t car_, other_;
};
SynthOptions* SceneEditSynthTest::base_ = nullptr;
uint32_t SceneEditSynthTest::car_ = 0;
uint32_t SceneEditSynthTest::other_ = 0;

// In every frame that sees it, the moved car's rendered instance mask matches the projection of
// its moved model through an independent z-buffer (semantic3d's, of the edited world mesh).
// Measured: IoU 0.9980 at worst over the 20 frames at 320x120 (edge pixels the renderer and
// the z-buffer round differently); 0.99 is the issue's bound.
TEST_F(SceneEditSynthTest, AMovedCarIsWhereItsMovedModelProjects) {
  const SynthOptions options = Edited(Move());
  const SynthSequence sequence(options);
  const TriangleMesh scene = sequence.world().SceneMesh();
  FaceBufferOptions buffer_options;
  buffer_options.max_depth_m = 1e4;
  int visible = 0;
  double worst = 1;
  for (int frame = 0; frame < kFrames; ++frame) {
    const cv::Mat rendered = sequence.Render(frame).left.instances == car_;
    const FaceBuffer buffer = RenderFaceBuffer(
        scene, options.Camera(), sequence.WorldFromLeft(frame).inverse(), buffer_options);
    cv::Mat projected(buffer.face.size(), CV_8UC1, cv::Scalar(0));
    for (int v = 0; v < buffer.face.rows; ++v) {
      for (int u = 0; u < buffer.face.cols; ++u) {
        const int f = buffer.face.at<int>(v, u);
        if (f >= 0 && scene.face_instances[f] == car_) projected.at<uint8_t>(v, u) = 255;
      }
    }
    const int uni = cv::countNonZero(rendered | projected);
    if (uni < 50) continue;  // not in view
    ++visible;
    const double iou = static_cast<double>(cv::countNonZero(rendered & projected)) / uni;
    worst = std::min(worst, iou);
    EXPECT_GE(iou, 0.99) << "frame " << frame;
  }
  EXPECT_GE(visible, kFrames / 2);
  std::printf("moved car %u: worst instance IoU %.4f over %d frames\n", car_, worst, visible);
}

// The pixels the moved car left show exactly what the world without it shows there: labels,
// instances and depth, bit for bit (never a stale vehicle).
TEST_F(SceneEditSynthTest, VacatedPixelsShowWhatIsBehind) {
  const SynthSequence before(*base_), moved(Edited(Move())),
      removed(Edited(R"({"op": "delete", "instance": )" + std::to_string(car_) + "}"));
  int vacated = 0;
  for (int frame = 0; frame < kFrames; frame += 3) {
    const synth::RenderedView a = before.Render(frame).left, b = moved.Render(frame).left,
                              c = removed.Render(frame).left;
    const cv::Mat left = (a.instances == car_) & (b.instances != car_);
    vacated += cv::countNonZero(left);
    EXPECT_EQ(cv::countNonZero(left & (b.labels != c.labels)), 0) << "frame " << frame;
    EXPECT_EQ(cv::countNonZero(left & (b.instances != c.instances)), 0) << "frame " << frame;
    EXPECT_EQ(cv::countNonZero(left & (b.depth != c.depth)), 0) << "frame " << frame;
  }
  EXPECT_GT(vacated, 500);
}

// The same edits give byte-identical datasets, and the edited synth.json reads back.
TEST_F(SceneEditSynthTest, TheSameEditsGiveByteIdenticalDatasets) {
  testing::ScratchDir dir;
  SynthOptions options = Edited(Move());
  options.frames = 3;
  WriteSynthSequence(options, dir / "a", NullProgress());
  WriteSynthSequence(SynthOptions::OfSequence(dir / "a"), dir / "b", NullProgress());
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(dir / "a")) {
    if (!entry.is_regular_file()) continue;
    const fs::path twin = dir / "b" / fs::relative(entry.path(), dir / "a");
    ASSERT_TRUE(fs::exists(twin)) << twin;
    EXPECT_EQ(ReadFileBytes(entry.path()), ReadFileBytes(twin)) << entry.path();
    ++files;
  }
  EXPECT_GT(files, 20);
  EXPECT_EQ(SynthOptions::OfSequence(dir / "b").ToJson(), options.ToJson());
}

}  // namespace
}  // namespace semap
