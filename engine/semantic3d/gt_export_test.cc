#include "semantic3d/gt_export.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "core/error.h"
#include "io/dataset.h"
#include "io/image_io.h"
#include "io/pfm.h"
#include "semantic3d/labelled_mesh_io.h"
#include "semantic3d/propagation.h"
#include "small_street.h"
#include "synth/sequence.h"
#include "testing.h"

namespace semap {
namespace {
namespace fs = std::filesystem;
using testing::ScratchDir;

// An n x n grid of unit squares in the plane z = 0, two triangles each; the squares listed in
// `missing` are left out.
TriangleMesh Grid(int n, const std::vector<int>& missing = {}) {
  TriangleMesh mesh;
  for (int y = 0; y <= n; ++y) {
    for (int x = 0; x <= n; ++x) mesh.vertices.emplace_back(x, y, 0);
  }
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      if (std::find(missing.begin(), missing.end(), x + y * n) != missing.end()) continue;
      const int a = x + y * (n + 1), b = a + 1, c = a + n + 1, d = c + 1;
      mesh.faces.emplace_back(a, b, d);
      mesh.faces.emplace_back(a, d, c);
    }
  }
  return mesh;
}

TEST(HolePatches, CoverHolesButNotTheOuterBorder) {
  int loops = -1;
  // A plain grid (and a single square) has one loop, its border: nothing to cover.
  EXPECT_TRUE(HolePatches(Grid(6), 200, &loops).empty());
  EXPECT_EQ(loops, 0);
  EXPECT_TRUE(HolePatches(Grid(1), 200, &loops).empty());
  // Two holes: 2x2 squares (a loop of 8 edges, covered by 6 triangles) and one square (4 edges,
  // 2 triangles).
  const TriangleMesh holed = Grid(8, {9, 10, 17, 18, 44});
  const std::vector<Eigen::Vector3i> patches = HolePatches(holed, 200, &loops);
  EXPECT_EQ(loops, 2);
  EXPECT_EQ(patches.size(), 8U);
  // Too large for the size limit: the 8-edge hole stays open.
  EXPECT_EQ(HolePatches(holed, 6, &loops).size(), 2U);
  EXPECT_EQ(loops, 1);
}

class GtExportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir;
    WriteSynthSequence(testing::SmallStreetOptions(6), dir_->path() / "world", NullProgress());
  }
  static void TearDownTestSuite() { delete dir_; }
  static ScratchDir* dir_;
};
ScratchDir* GtExportTest::dir_ = nullptr;

// The world's own labelled mesh exported into its frames reproduces the renderer's ground truth
// (labels, instances and depth), which is the check the issue asks for at full size.
TEST_F(GtExportTest, TheWorldMeshReproducesTheGroundTruth) {
  const Dataset dataset = Dataset::Open(dir_->path() / "world");
  const LabelSet labels = LabelSet::Load(*dataset.gt_label_set());
  const LabelledMesh world = ReadLabelledMesh(*dataset.world_mesh(), labels);
  const std::vector<int> frames = {0, 2, 5};
  GtExportOptions options;
  const fs::path out = dir_->path() / "gt";
  const GtExportSummary s = ExportGroundTruth(dataset, dataset.poses(), world.mesh, frames, options,
                                              labels, {}, out, NullProgress());
  ASSERT_EQ(s.frames.size(), 3U);
  const GtExportLayout layout(out);
  for (const fs::path& file : {layout.Labels(2), layout.Instances(2), layout.Depth(2),
                               layout.Color(2), layout.Summary()}) {
    EXPECT_TRUE(fs::exists(file)) << file;
  }
  // Where the mesh is within range. Measured on these small frames: every pixel and every
  // instance exact (at full size 19 pixels in a million differ, on label edges, where the
  // renderer's and the z-buffer's pixel-centre tests round differently).
  EXPECT_GT(s.evaluation["label_agreement"].get<double>(), 0.9999);
  EXPECT_GT(s.evaluation["instance_pooled_iou"].get<double>(), 0.999);
  // The rest of the truth is sky or beyond the 30 m range. Measured: 73 %.
  EXPECT_GT(s.evaluation["truth_coverage"].get<double>(), 0.6);
  // Depth: the same surface as the renderer's exact depth, within a millimetre on the median.
  const cv::Mat exported = ReadPfm(layout.Depth(2));
  const cv::Mat truth = ReadPfm(*dataset.frames()[2].gt_depth);
  std::vector<float> errors;
  for (int v = 0; v < truth.rows; ++v) {
    for (int u = 0; u < truth.cols; ++u) {
      const float a = exported.at<float>(v, u), b = truth.at<float>(v, u);
      if (a > 0 && b > 0) errors.push_back(std::abs(a - b));
    }
  }
  ASSERT_GT(errors.size(), 10000U);
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  EXPECT_LT(errors[errors.size() / 2], 1e-3);
}

// Hand labels override the projection; the depth check voids pixels whose frame depth
// disagrees; missing surface is void.
TEST_F(GtExportTest, OverridesDepthCheckAndVoid) {
  const Dataset dataset = Dataset::Open(dir_->path() / "world");
  const LabelSet labels = LabelSet::Load(*dataset.gt_label_set());
  const LabelledMesh world = ReadLabelledMesh(*dataset.world_mesh(), labels);
  const cv::Size size = dataset.image_size();
  const uint8_t void_id = labels.void_id();
  GtExportInputs inputs;
  // Frame 1's depth is 5 m off in the left half, exact in the right half.
  inputs.depth = [&](int frame) {
    cv::Mat d = ReadPfm(*dataset.frames()[frame].gt_depth);
    d(cv::Rect(0, 0, size.width / 2, size.height)) += 5.0F;
    return d;
  };
  // A hand-labelled square of class 3 in frame 1, in the left half.
  inputs.override_labels = [&](int frame) -> std::optional<GtOverride> {
    if (frame != 1) return std::nullopt;
    GtOverride hand{cv::Mat(size, CV_8UC1, cv::Scalar(void_id)), cv::Mat()};
    hand.labels(cv::Rect(20, 60, 20, 20)).setTo(3);
    return hand;
  };
  GtExportOptions options;
  options.depth_check_m = 0.5;
  const fs::path out = dir_->path() / "checked";
  const GtExportSummary s = ExportGroundTruth(dataset, dataset.poses(), world.mesh, {1}, options,
                                              labels, inputs, out, NullProgress());
  const cv::Mat ids = ReadImage(GtExportLayout(out).Labels(1));
  const cv::Mat truth = ReadImage(*dataset.frames()[1].gt_labels);
  EXPECT_EQ(s.frames[0].overridden, 400);
  EXPECT_EQ(cv::countNonZero(ids(cv::Rect(20, 60, 20, 20)) != 3), 0);
  // The left half fails the check wherever the truth has depth (everything but the sky, which
  // has no surface): all void but the hand-labelled square, which overrides the check too.
  const cv::Mat left = ids(cv::Rect(0, 0, size.width / 2, size.height));
  EXPECT_EQ(cv::countNonZero(left != void_id), 400);
  EXPECT_GT(s.frames[0].depth_failed, size.area() / 4);
  // The right half passes: it is the projection.
  const cv::Rect right(size.width / 2 + 1, 0, size.width / 2 - 1, size.height);
  const cv::Mat drawn = ids(right) != void_id;
  EXPECT_GT(cv::countNonZero(drawn), right.area() / 2);
  EXPECT_LT(cv::countNonZero(drawn & (ids(right) != truth(right))), right.area() / 100);

  // Bad input: a depth map of the wrong size names the frame.
  inputs.depth = [](int) { return cv::Mat(10, 10, CV_32FC1, cv::Scalar(1)); };
  try {
    ExportGroundTruth(dataset, dataset.poses(), world.mesh, {1}, options, labels, inputs,
                      dir_->path() / "bad", NullProgress());
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame 1's depth map is 10x10"), std::string::npos)
        << e.what();
  }
  TriangleMesh unlabelled = world.mesh;
  unlabelled.face_labels.clear();
  EXPECT_THROW(ExportGroundTruth(dataset, dataset.poses(), unlabelled, {1}, {}, labels, {},
                                 dir_->path() / "bad", NullProgress()),
               Error);
}

// One frame's ground truth lifted onto the world mesh carries to its neighbours: exact where
// they see what it saw (the labels come from the same faces), less of each frame covered the
// farther it is.
TEST_F(GtExportTest, OneFramesLabelsCarryToItsNeighbours) {
  const Dataset dataset = Dataset::Open(dir_->path() / "world");
  const LabelSet labels = LabelSet::Load(*dataset.gt_label_set());
  const TriangleMesh world = ReadLabelledMesh(*dataset.world_mesh(), labels).mesh;
  FrameLabelSource gt;
  gt.ground_truth = true;
  const PropagationSummary s =
      PropagateFrameLabels(dataset, dataset.poses(), world, 2, gt, {0, 1, 2, 3, 4, 5},
                           GtExportOptions{}, labels, dir_->path() / "propagated", NullProgress());
  EXPECT_GT(s.faces_lifted, 1000);
  ASSERT_EQ(s.by_distance.size(), 4U);  // distances 0..3
  // Measured: agreement 99.x % at every distance; coverage falls from the source frame's own.
  for (const auto& row : s.by_distance) {
    EXPECT_GT(row["agreement"].get<double>(), 0.97) << row.dump();
  }
  EXPECT_GT(s.by_distance[0]["coverage"].get<double>(), s.by_distance[3]["coverage"].get<double>());
  FrameLabelSource none;  // hand labels nobody made
  none.annotations = true;
  none.dir = dir_->path() / "no-labels";
  EXPECT_THROW(PropagateFrameLabels(dataset, dataset.poses(), world, 2, none, {1}, {}, labels,
                                    dir_->path() / "x", NullProgress()),
               Error);
}

}  // namespace
}  // namespace semap
