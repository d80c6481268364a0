// Render tests: fixed scenes rendered offscreen and compared with baseline PNGs under the
// tolerance documented in image_compare.h. They need an X server (ctest runs under xvfb-run,
// scripts/test.sh) and skip without one. SEMAP_UPDATE_BASELINES=1 rewrites the baselines.

#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/imgproc.hpp>

#include "core/label_set.h"
#include "image_compare.h"
#include "ui/image_compose.h"
#include "ui/mesh_coloring.h"
#include "ui/offscreen_window.h"
#include "ui/scene_renderer.h"

namespace semap::render_testing {
namespace {

using ui::MeshColoring;

#define SEMAP_REQUIRE_DISPLAY()                                                     \
  do {                                                                              \
    if (std::getenv("DISPLAY") == nullptr) GTEST_SKIP() << "no X server (DISPLAY)"; \
  } while (0)

// Appends an axis-aligned box [lo, hi] with every face labelled `label`.
void AddBox(TriangleMesh& mesh, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi,
            uint8_t label) {
  const int base = static_cast<int>(mesh.vertices.size());
  for (int i = 0; i < 8; ++i) {
    mesh.vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(),
                               i & 4 ? hi.z() : lo.z());
  }
  static constexpr int kQuads[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1},
                                       {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
  for (const auto& q : kQuads) {
    mesh.faces.emplace_back(base + q[0], base + q[1], base + q[2]);
    mesh.faces.emplace_back(base + q[0], base + q[2], base + q[3]);
    mesh.face_labels.insert(mesh.face_labels.end(), 2, label);
  }
}

// A street: road (0) between pavements (3), a building (1), a car (2) and a tree trunk (5);
// y points down as in KITTI, the road at y = 0.
TriangleMesh Street() {
  TriangleMesh mesh;
  AddBox(mesh, {-4, 0, -5}, {4, 0.1f, 45}, 0);
  AddBox(mesh, {-7, -0.15f, -5}, {-4, 0.1f, 45}, 3);
  AddBox(mesh, {4, -0.15f, -5}, {7, 0.1f, 45}, 3);
  AddBox(mesh, {7, -9, 5}, {15, 0.1f, 25}, 1);
  AddBox(mesh, {1, -1.5f, 15}, {2.8f, 0, 19.5f}, 2);
  AddBox(mesh, {-6, -4, 22}, {-5.4f, 0, 22.6f}, 5);
  return mesh;
}

std::vector<Pose> Drive() {
  std::vector<Pose> poses;
  for (int i = 0; i < 8; ++i) {
    Pose pose = Pose::Identity();
    pose.translation() = Vec3(-1.5, -1.65, 4.0 * i);
    poses.push_back(pose);
  }
  return poses;
}

PinholeCamera Kitti() {
  return {.fx = 718.856, .fy = 718.856, .cx = 607.19, .cy = 185.22, .width = 1241, .height = 376};
}

TEST(RenderTest, MeshByLabelFromTheChaseCameraOfAFrame) {
  SEMAP_REQUIRE_DISPLAY();
  const TriangleMesh mesh = Street();
  ui::SceneRenderer scene;
  scene.SetMesh(mesh, ui::ColorMesh(mesh, MeshColoring::kLabel, LabelSet::Load("road13")));
  scene.SetTrajectory(Drive(), Kitti(), 1.0, 1);
  scene.HighlightFrame(3);
  ui::OffscreenWindow window(scene, {320, 240});
  const std::string mismatch =
      CheckAgainstBaseline(window.Render(ui::ChaseCamera(Drive()[3])), "mesh_label_chase");
  EXPECT_EQ(mismatch, "");
}

TEST(RenderTest, MeshByHeightOverviewWithoutFrustums) {
  SEMAP_REQUIRE_DISPLAY();
  const TriangleMesh mesh = Street();
  ui::SceneRenderer scene;
  scene.SetMesh(mesh, ui::ColorMesh(mesh, MeshColoring::kHeight, LabelSet::Load("road13")));
  scene.SetTrajectory(Drive(), Kitti(), 1.0, 1);
  scene.SetLayerVisible(ui::SceneLayer::kFrustums, false);
  scene.ResetCamera();
  ui::OffscreenWindow window(scene, {320, 240});
  EXPECT_EQ(CheckAgainstBaseline(window.Render(), "mesh_height_overview"), "");
}

TEST(RenderTest, PickingFindsTheFaceAndTheCameraUnderAPixel) {
  SEMAP_REQUIRE_DISPLAY();
  const TriangleMesh mesh = Street();
  ui::SceneRenderer scene;
  scene.SetMesh(mesh, ui::ColorMesh(mesh, MeshColoring::kLabel, LabelSet::Load("road13")));
  scene.SetTrajectory(Drive(), Kitti(), 1.0, 1);
  ui::OffscreenWindow window(scene, {320, 240});
  // Straight down onto the road in front of frame 0's camera: the centre pixel is road.
  ui::ViewCamera top;
  top.position = {0, -30, 10};
  top.focal_point = {0, 0, 10};
  top.view_up = {0, 0, 1};
  window.Render(top);
  const ui::ScenePick road = scene.Pick(160, 120);
  ASSERT_EQ(road.kind, ui::ScenePick::Kind::kMeshFace);
  EXPECT_EQ(mesh.face_labels[road.face], 0);
  EXPECT_NEAR(road.point.z(), 10, 0.2);
  // With the mesh hidden, a camera frustum is what lies under frame 2's camera centre.
  scene.SetLayerVisible(ui::SceneLayer::kMesh, false);
  top.position = {-1.5, -31.65, 8};  // above the apex, where its 4 edges meet
  top.focal_point = {-1.5, -1.65, 8};
  window.Render(top);
  const ui::ScenePick camera = scene.Pick(160, 120);
  ASSERT_EQ(camera.kind, ui::ScenePick::Kind::kCamera);
  EXPECT_EQ(camera.frame, 2);
}

TEST(RenderTest, ImageViewGroundTruthOverPrediction) {
  // A synthetic frame: a horizontal ramp, labels in three bands, depth rising to the bottom.
  ui::FrameImages frame;
  frame.left = cv::Mat(60, 160, CV_8UC1);
  for (int x = 0; x < 160; ++x) frame.left.col(x).setTo(40 + x);
  frame.gt_labels = cv::Mat(60, 160, CV_8UC1, cv::Scalar(0));
  frame.gt_labels.rowRange(0, 20).setTo(7);
  frame.gt_labels.colRange(100, 130).setTo(2);
  frame.pred_labels = frame.gt_labels.clone();
  frame.pred_labels.colRange(90, 100).setTo(2);
  frame.gt_depth = cv::Mat(60, 160, CV_32FC1);
  for (int y = 0; y < 60; ++y) frame.gt_depth.row(y).setTo(60.0f - y);
  ui::ImageViewOptions options;
  options.side_by_side = true;
  options.opacity = 0.6;
  const cv::Mat labels = ui::ComposeImage(frame, LabelSet::Load("road13"), options);
  options.overlay = ui::ImageOverlay::kDepth;
  options.side_by_side = false;
  const cv::Mat depth = ui::ComposeImage(frame, LabelSet::Load("road13"), options);
  cv::Mat both;
  cv::vconcat(labels, depth, both);
  EXPECT_EQ(CheckAgainstBaseline(both, "image_overlays"), "");
}

TEST(ImageCompareTest, ToleratesSmallShiftsAndCatchesAChangedRegion) {
  cv::Mat a(100, 100, CV_8UC3, cv::Scalar(50, 100, 150));
  cv::Mat b = a + cv::Scalar(20, 20, 20);  // within the per-channel tolerance
  EXPECT_TRUE(CompareImages(a, b).matches());
  b(cv::Rect(0, 0, 10, 10)).setTo(cv::Scalar(0, 0, 0));  // 1 % of the pixels
  const Comparison c = CompareImages(a, b);
  EXPECT_FALSE(c.matches());
  EXPECT_NEAR(c.differing_fraction, 0.01, 1e-9);
  EXPECT_EQ(c.difference.at<cv::Vec3b>(5, 5), cv::Vec3b(0, 0, 255));
  EXPECT_FALSE(CompareImages(a, cv::Mat(10, 10, CV_8UC3)).matches());
}

}  // namespace
}  // namespace semap::render_testing
