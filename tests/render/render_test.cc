// Render tests: fixed scenes rendered offscreen and compared with baseline PNGs under the
// tolerance documented in image_compare.h. They need an X server (ctest runs under xvfb-run,
// scripts/test.sh) and skip without one. SEMAP_UPDATE_BASELINES=1 rewrites the baselines.

#include <gtest/gtest.h>

#include <QApplication>
#include <QTest>
#include <cstdlib>
#include <opencv2/imgproc.hpp>

#include "core/label_set.h"
#include "groundmap/groundmap_sequence.h"
#include "gui_testing.h"
#include "image_compare.h"
#include "testing.h"
#include "ui/map_view.h"
#include "ui/offscreen_window.h"
#include "ui/scene_renderer.h"
#include "ui/workspace/ground_map_layer.h"
#include "ui/workspace/image_compose.h"
#include "ui/workspace/mesh_coloring.h"
#include "ui/workspace/scan_layer.h"
#include "ui/workspace/workspace.h"

namespace semap::render_testing {
namespace {

using ui::MeshColoring;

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

// A street (road13): road (0) between pavements (4), a building (1), a car (2) and a tree
// trunk (5); y points down as in KITTI, the road at y = 0.
TriangleMesh Street() {
  TriangleMesh mesh;
  AddBox(mesh, {-4, 0, -5}, {4, 0.1f, 45}, 0);
  AddBox(mesh, {-7, -0.15f, -5}, {-4, 0.1f, 45}, 4);
  AddBox(mesh, {4, -0.15f, -5}, {7, 0.1f, 45}, 4);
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

// 30 m straight down onto the road 10 m ahead of the street's start (x 0, z 10).
ui::ViewCamera AboveTheRoad() {
  ui::ViewCamera top;
  top.position = {0, -30, 10};
  top.focal_point = {0, 0, 10};
  top.view_up = {0, 0, 1};
  return top;
}

TEST(RenderTest, PickingFindsTheFaceAndTheCameraUnderAPixel) {
  SEMAP_REQUIRE_DISPLAY();
  const TriangleMesh mesh = Street();
  ui::SceneRenderer scene;
  scene.SetMesh(mesh, ui::ColorMesh(mesh, MeshColoring::kLabel, LabelSet::Load("road13")));
  scene.SetTrajectory(Drive(), Kitti(), 1.0, 1);
  ui::OffscreenWindow window(scene, {320, 240});
  // Straight down onto the road in front of frame 0's camera: the centre pixel is road.
  ui::ViewCamera top = AboveTheRoad();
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

// Issue B2: with the mesh hidden, a click on an octree cube reports that cube (its class), not
// the ground map cell or the mesh behind it.
TEST(RenderTest, PickingFindsTheVoxelInFrontOfTheMap) {
  SEMAP_REQUIRE_DISPLAY();
  const TriangleMesh mesh = Street();
  ui::SceneRenderer scene;
  scene.SetMesh(mesh, ui::ColorMesh(mesh, MeshColoring::kLabel, LabelSet::Load("road13")));
  ui::VoxelSet voxels;
  for (int i = 0; i < 5; ++i) {  // a column of 0.5 m cubes standing on the road at z = 10
    voxels.centres.emplace_back(0.0f, -0.25f - 0.5f * i, 10.0f);
    voxels.sizes.push_back(0.5f);
    voxels.labels.push_back(2);
    voxels.confidence.push_back(0.8f);
    voxels.free.push_back(0);
  }
  scene.SetVoxels(voxels, ui::LabelPalette(LabelSet::Load("road13")), false);
  ui::OffscreenWindow window(scene, {320, 240});
  const ui::ViewCamera top = AboveTheRoad();
  window.Render(top);
  ui::ScenePick pick = scene.Pick(160, 120);
  ASSERT_EQ(pick.kind, ui::ScenePick::Kind::kVoxel);
  EXPECT_EQ(pick.voxel, 4);  // the top cube, nearest the camera
  EXPECT_NEAR(pick.point.y(), -2.5, 0.05);
  scene.SetLayerVisible(ui::SceneLayer::kMesh, false);
  window.Render(top);
  pick = scene.Pick(160, 120);
  ASSERT_EQ(pick.kind, ui::ScenePick::Kind::kVoxel);
  EXPECT_EQ(pick.voxel, 4);
  // Hidden cubes are not picked.
  scene.SetLayerVisible(ui::SceneLayer::kOctree, false);
  window.Render(top);
  EXPECT_NE(scene.Pick(160, 120).kind, ui::ScenePick::Kind::kVoxel);
}

// Pick markers and the measured line with its length (issue 23), over the street.
TEST(RenderTest, MarkersAndTheMeasuredDistance) {
  SEMAP_REQUIRE_DISPLAY();
  const TriangleMesh mesh = Street();
  ui::SceneRenderer scene;
  scene.SetMesh(mesh, ui::ColorMesh(mesh, MeshColoring::kLabel, LabelSet::Load("road13")));
  scene.SetMarkers({Vec3(-2, -0.05, 6), Vec3(2, -0.05, 14)});  // just above the road
  ui::OffscreenWindow window(scene, {320, 240});
  ui::ViewCamera camera;
  camera.position = {0, -14, -2};
  camera.focal_point = {0, 0, 10};
  camera.view_up = {0, -1, 0};
  const cv::Mat marked = window.Render(camera).clone();
  EXPECT_EQ(CheckAgainstBaseline(marked, "markers"), "");
  scene.SetMarkers({});
  EXPECT_FALSE(CompareImages(window.Render(camera), marked).matches());
}

// The street's ground as the map stage writes it: 0.25 m cells in 16 m tiles over x -10..10,
// z -5..45, road between pavements, grass beyond, the car's footprint, and a never-observed
// corner (x > 7, z > 20) that must stay transparent.
void WriteStreetMap(const std::filesystem::path& dir) {
  GroundMapSolution solution;
  solution.cell_m = 0.25;
  solution.tile_cells = 64;
  for (int tz = -1; tz <= 2; ++tz) {
    for (int tx = -1; tx <= 0; ++tx) {
      TileLabels& tile = solution.tiles[{tx, tz}];
      tile.crf.assign(64 * 64, GroundMapSolution::kUnobserved);
      tile.confidence.assign(64 * 64, 0);
      for (int j = 0; j < 64; ++j) {
        for (int i = 0; i < 64; ++i) {
          const double x = (tx * 64 + i + 0.5) * 0.25, z = (tz * 64 + j + 0.5) * 0.25;
          if (x < -10 || x > 10 || z < -5 || z > 45 || (x > 7 && z > 20)) continue;
          const bool car = x > 1 && x < 2.8 && z > 15 && z < 19.5;
          const uint8_t label = car ? 2 : std::abs(x) < 4 ? 0 : std::abs(x) < 7 ? 4 : 6;
          tile.crf[i + 64 * j] = label;
          tile.confidence[i + 64 * j] = 200;
          ++solution.observed_cells;
        }
      }
      tile.unary = tile.crf;
    }
  }
  WriteGroundMap(solution, LabelSet::Load("road13"), {{"label_set", "road13"}}, 1'000'000, 1024,
                 dir);
}

TEST(RenderTest, GroundMapFromAboveWithTheVehicle) {
  SEMAP_REQUIRE_DISPLAY();
  semap::testing::ScratchDir dir;
  WriteStreetMap(dir.path());
  const ui::GroundMapLayer map = ui::GroundMapLayer::Load(dir.path(), Drive());
  ui::SceneRenderer scene;
  scene.SetGroundMap(&map);
  scene.SetTrajectory(Drive(), Kitti(), 1.0, 1);
  scene.HighlightFrame(3);
  ui::OffscreenWindow window(scene, {320, 240});
  // 30 m top to bottom around frame 3 (x -1.5, z 12): the road runs up the image.
  const ui::ViewCamera top = ui::TopDownCamera(-1.5, 12, 0, 15);
  EXPECT_EQ(CheckAgainstBaseline(window.Render(top), "map_top_down"), "");
  // 2 m ahead of frame 3 (16 px north of the centre, clear of its frustum's edges): road.
  const ui::ScenePick centre = scene.Pick(160, 120 + 16);
  ASSERT_EQ(centre.kind, ui::ScenePick::Kind::kMapCell);
  EXPECT_NEAR(centre.point.x(), -1.5, 0.2);
  EXPECT_NEAR(centre.point.z(), 14, 0.2);
  // The map lies on the ground, the camera height (1.65 m) below the drive at y = -1.65, and a
  // little lower so that a mesh's road wins over it.
  EXPECT_NEAR(centre.point.y(), ui::GroundMapLayer::kBelowGroundM, 1e-3);
  const auto cell = map.CellAt(centre.point.x(), centre.point.z());
  ASSERT_TRUE(cell);
  EXPECT_EQ(cell->label, 0);
  // The car's footprint (x 1..2.8, z 15..19.5): 3.5 m east and 5 m north, 8 px per metre.
  const ui::ScenePick car = scene.Pick(160 + 28, 120 + 40);
  ASSERT_EQ(car.kind, ui::ScenePick::Kind::kMapCell);
  EXPECT_EQ(map.CellAt(car.point.x(), car.point.z())->label, 2);
}

// The overhead view as drawn: the street map around frame 3, its scale bar and the picked cell
// (a click on the road ahead of the current frame).
TEST(RenderTest, OverheadViewScaleBarAndPickedCell) {
  SEMAP_REQUIRE_DISPLAY();
  TestApp();
  semap::testing::ScratchDir dir;
  WriteStreetMap(dir.path());
  const ui::GroundMapLayer map = ui::GroundMapLayer::Load(dir.path(), Drive());
  ui::Workspace workspace;  // nothing open: the view is given its map and trajectory
  ui::MapView view(workspace);
  view.resize(480, 300);
  view.SetGroundMap(&map);
  view.SetTrajectory(Drive(), {{0, static_cast<int>(Drive().size())}});
  view.SetCurrentFrame(3);
  view.show();
  QApplication::processEvents();
  QTest::mouseClick(&view, Qt::LeftButton, {}, QPoint(250, 110));
  ASSERT_TRUE(view.picked());
  const QImage shot = view.grab().toImage().convertToFormat(QImage::Format_RGB32);
  cv::Mat bgr;
  cv::cvtColor(cv::Mat(shot.height(), shot.width(), CV_8UC4, const_cast<uchar*>(shot.bits()),
                       shot.bytesPerLine()),
               bgr, cv::COLOR_BGRA2BGR);
  EXPECT_EQ(CheckAgainstBaseline(bgr, "overhead_scale_bar"), "");
}

// A LiDAR scan over the street, coloured by height: a ring on the road and a post, seen from
// behind and above.
TEST(RenderTest, ScanPointsByHeight) {
  SEMAP_REQUIRE_DISPLAY();
  const TriangleMesh mesh = Street();
  ui::SceneRenderer scene;
  scene.SetMesh(mesh, ui::ColorMesh(mesh, MeshColoring::kLabel, LabelSet::Load("road13")));
  std::vector<Eigen::Vector4f> scan;  // velodyne frame: x forward, y left, z up
  for (int ring = 0; ring < 6; ++ring) {
    for (int i = 0; i < 720; ++i) {
      const float a = i * static_cast<float>(M_PI) / 360, r = 4.0f + 1.5f * ring;
      scan.emplace_back(r * std::cos(a), r * std::sin(a), -1.6f, 0);  // 5 cm above
    }
  }
  for (int i = 0; i < 200; ++i) scan.emplace_back(8, 3, -1.6f + 0.02f * i, 0);  // a 4 m post
  Pose cam_from_velo = Pose::Identity();
  cam_from_velo.linear() << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  const ui::ScanPoints points = ui::PlaceScan(scan, Drive()[2] * cam_from_velo, nullptr, {});
  scene.SetScan(points);
  ui::OffscreenWindow window(scene, {320, 240});
  const cv::Mat shown = window.Render(ui::ChaseCamera(Drive()[2])).clone();
  EXPECT_EQ(CheckAgainstBaseline(shown, "scan_points"), "");
  scene.SetScan({});
  EXPECT_FALSE(CompareImages(window.Render(ui::ChaseCamera(Drive()[2])), shown).matches());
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

TEST(ImageCompareTest, ToleratesAMovedEdgePixelAndCatchesSmallLayersAndShifts) {
  const cv::Mat a(100, 100, CV_8UC3, cv::Scalar(50, 100, 150));
  cv::Mat b = a.clone();
  b(cv::Rect(0, 0, 20, 1)).setTo(cv::Scalar(0, 0, 0));  // 0.2 %: anti-aliased edges moved
  EXPECT_TRUE(CompareImages(a, b).matches());
  b(cv::Rect(0, 0, 30, 1)).setTo(cv::Scalar(0, 0, 0));  // 0.3 %: a thin layer lost
  EXPECT_FALSE(CompareImages(a, b).matches());
  b = a.clone();
  b(cv::Rect(0, 0, 10, 10)).setTo(cv::Scalar(0, 0, 0));  // 1 % of the pixels
  const Comparison c = CompareImages(a, b);
  EXPECT_FALSE(c.matches());
  EXPECT_NEAR(c.differing_fraction, 0.01, 1e-9);
  EXPECT_EQ(c.difference.at<cv::Vec3b>(5, 5), cv::Vec3b(0, 0, 255));
  // Every pixel 2 levels off passes; every pixel 3 levels off (within the per-pixel
  // tolerance) fails on the mean.
  EXPECT_TRUE(CompareImages(a, a + cv::Scalar(2, 2, 2)).matches());
  const Comparison shifted = CompareImages(a, a + cv::Scalar(3, 3, 3));
  EXPECT_EQ(shifted.differing_fraction, 0.0);
  EXPECT_NEAR(shifted.mean_difference, 3.0, 1e-9);
  EXPECT_FALSE(shifted.matches());
  EXPECT_FALSE(CompareImages(a, cv::Mat(10, 10, CV_8UC3)).matches());
}

}  // namespace
}  // namespace semap::render_testing
