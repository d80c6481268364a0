#include "ui/workspace/scene_model.h"

#include <gtest/gtest.h>

#include "io/atomic_file.h"
#include "io/frame_labels.h"
#include "io/image_io.h"
#include "io/kitti.h"
#include "io/ply.h"
#include "io/project.h"
#include "synth/sequence.h"
#include "testing.h"
#include "ui/scene_setup.h"

namespace semap::ui {
namespace {

using semap::testing::ErrorOf;
using semap::testing::ScratchDir;

// A 3-frame synthetic world (small images) as the dataset, and a project folder beside it.
class SceneModelTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir;
    SynthOptions options;
    options.frames = 3;
    options.width = 96;
    options.height = 48;
    options.fx = 60;
    options.cx = 48;
    options.cy = 24;
    WriteSynthSequence(options, *dir_ / "dataset", NullProgress());
  }
  static void TearDownTestSuite() { delete dir_; }

  // A project with `stages` recorded, each with its outputs written.
  std::filesystem::path MakeProject(bool with_outputs) {
    const auto project_dir = *dir_ / ("project" + std::to_string(counter_++));
    Project project = Project::OpenOrCreate(project_dir);
    project.SetDataset({{"path", (*dir_ / "dataset").string()}});
    if (with_outputs) {
      TriangleMesh mesh;
      mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}};
      mesh.vertex_colors = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}};
      mesh.faces = {{0, 1, 2}};
      WritePly(project_dir / "fusion" / "mesh.ply", mesh);
      WritePly(project_dir / "fusion" / "tiles" / "tile_0_0.ply", mesh);
      StageRecord fusion;
      fusion.outputs = {"fusion/mesh.ply", "fusion/tiles/tile_0_0.ply"};
      project.RecordStage("fusion", fusion);
      // Odometry poses differing from the dataset's, to see which trajectory is used.
      std::vector<Pose> poses(3, Pose::Identity());
      for (int i = 0; i < 3; ++i) poses[i].translation() = Vec3(100 + i, 0, 0);
      WriteKittiPoses(project_dir / "odometry" / "poses.txt", poses);
      StageRecord odometry;
      odometry.outputs = {"odometry/poses.txt"};
      project.RecordStage("odometry", odometry);
      WriteImage(LabelIndexPath(project_dir / "labels", FrameStem(1)),
                 cv::Mat(48, 96, CV_8UC1, cv::Scalar(2)));
      StageRecord labels;
      labels.outputs = {"labels/index", "labels/color", "labels/scores"};
      project.RecordStage("labels", labels);
      semap::testing::WriteFile(project_dir / "octree" / "octree.sot", "x");
      StageRecord octree;
      octree.outputs = {"octree/octree.ot", "octree/octree.sot"};
      project.RecordStage("octree", octree);
      semap::testing::WriteFile(project_dir / "groundmap" / "map.json", "{}");
      StageRecord groundmap;
      groundmap.outputs = {"groundmap/map.png", "groundmap/map.json"};  // map.png is missing
      project.RecordStage("groundmap", groundmap);
    }
    project.Save();
    return project_dir;
  }

  static ScratchDir* dir_;
  static inline int counter_ = 0;  // one project folder per call across the suite
};

ScratchDir* SceneModelTest::dir_ = nullptr;

TEST_F(SceneModelTest, BareDatasetHasWorldMeshGroundTruthAndNoProjectLayers) {
  const SceneModel model = SceneModel::Open(*dir_ / "dataset");
  EXPECT_FALSE(model.project_dir());
  ASSERT_TRUE(model.dataset());
  EXPECT_EQ(model.num_frames(), 3);
  EXPECT_EQ(model.labels().name(), "road13");
  ASSERT_EQ(model.meshes().size(), 1u);
  EXPECT_EQ(model.meshes()[0].name, "world");
  EXPECT_EQ(model.trajectory_source(), "dataset");
  EXPECT_EQ(model.trajectory().size(), 3u);
  EXPECT_FALSE(model.octree_file());
  EXPECT_FALSE(model.map_file());
  const FrameImages frame = model.LoadFrame(1);
  EXPECT_EQ(frame.left.size(), cv::Size(96, 48));
  EXPECT_FALSE(frame.right.empty());
  EXPECT_EQ(frame.gt_labels.type(), CV_8UC1);
  EXPECT_EQ(frame.gt_depth.type(), CV_32FC1);
  EXPECT_TRUE(frame.pred_depth.empty());
  EXPECT_TRUE(frame.pred_labels.empty());
}

TEST_F(SceneModelTest, ProjectLayersComeFromTheManifestsOutputs) {
  const SceneModel model = SceneModel::Open(MakeProject(true));
  ASSERT_TRUE(model.project_dir());
  ASSERT_EQ(model.meshes().size(), 2u);  // tiles are not offered as meshes
  EXPECT_EQ(model.meshes()[0].name, "fusion");
  EXPECT_EQ(model.meshes()[1].name, "world");
  EXPECT_EQ(model.trajectory_source(), "odometry");
  EXPECT_DOUBLE_EQ(model.trajectory()[2].translation().x(), 102);
  EXPECT_TRUE(model.octree_file());
  ASSERT_TRUE(model.map_file());
  EXPECT_EQ(model.map_file()->filename(), "map.json");
  EXPECT_EQ(model.LoadFrame(1).pred_labels.at<uint8_t>(10, 10), 2);
  EXPECT_TRUE(model.LoadFrame(0).pred_labels.empty());  // that frame has none
  // Label colouring picks the labelled world mesh, RGB the first (the fusion stage's).
  EXPECT_EQ(ChooseMesh(model, "", MeshColoring::kLabel), 1u);
  EXPECT_EQ(ChooseMesh(model, "", MeshColoring::kRgb), 0u);
  EXPECT_EQ(ChooseMesh(model, "", MeshColoring::kConfidence), 1u);  // not the fusion mesh
  EXPECT_NE(ErrorOf([&] { ChooseMesh(model, "octree", MeshColoring::kRgb); }).find("fusion, world"),
            std::string::npos);
}

TEST_F(SceneModelTest, ProjectWithoutOutputsStillShowsItsDataset) {
  const SceneModel model = SceneModel::Open(MakeProject(false));
  EXPECT_EQ(model.trajectory_source(), "dataset");
  EXPECT_EQ(model.meshes().size(), 1u);
  EXPECT_NE(model.Describe().find("octree: none"), std::string::npos);
}

TEST_F(SceneModelTest, AnAreasTrajectoryIsOnePiecePerDrive) {
  // The dataset and the drive back along it (its own world, the same one), as an area.
  SynthOptions back = SynthOptions::OfSequence(*dir_ / "dataset");
  back.reverse = true;
  WriteSynthSequence(back, *dir_ / "back", NullProgress());
  WriteTextFileAtomically(*dir_ / "area.json",
                          R"({"format": "semap-area", "version": 1,
                              "drives": [{"dataset": "dataset"}, {"dataset": "back"}]})");
  const SceneModel area = SceneModel::Open(*dir_ / "area.json");
  ASSERT_EQ(area.trajectory().size(), 6u);
  EXPECT_EQ(area.TrajectoryPieces(), (std::vector<std::pair<int, int>>{{0, 3}, {3, 6}}));
  const SceneModel drive = SceneModel::Open(*dir_ / "dataset");
  EXPECT_EQ(drive.TrajectoryPieces(), (std::vector<std::pair<int, int>>{{0, 3}}));
}

TEST_F(SceneModelTest, MissingPathIsAnErrorNamingIt) {
  EXPECT_NE(ErrorOf([&] { SceneModel::Open(*dir_ / "nowhere"); }).find("nowhere: does not exist"),
            std::string::npos);
}

TEST(MeshOutputTest, RecognisesMergedMeshesNotTiles) {
  EXPECT_TRUE(IsMeshOutput("fusion/mesh.ply"));
  EXPECT_TRUE(IsMeshOutput("semantic3d/labelled_mesh.ply"));
  EXPECT_FALSE(IsMeshOutput("fusion/tiles/tile_0_0.ply"));
  EXPECT_FALSE(IsMeshOutput("depth/clouds/000001.ply"));
}

TEST(FrustumStrideTest, KeepsAtMostAboutOneHundredFiftyFrustums) {
  EXPECT_EQ(FrustumStride(0), 1);
  EXPECT_EQ(FrustumStride(150), 1);
  EXPECT_EQ(FrustumStride(151), 2);
  EXPECT_LE(4541 / FrustumStride(4541), 150);
}

}  // namespace
}  // namespace semap::ui
