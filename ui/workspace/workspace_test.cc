// The workspace on a real (small) project, without a display: opening it, its layers, frames,
// the inspect tool, background loading and cancelling, pre-labelling frames through the mesh. One
// process (ONE_PROCESS): the fixture runs the pipeline once for all cases.
#include "ui/workspace/workspace.h"

#include <gtest/gtest.h>

#include <QCoreApplication>
#include <QSignalSpy>
#include <opencv2/core.hpp>

#include "core/progress.h"
#include "io/image_io.h"
#include "octree/semantic_octree.h"
#include "pipeline/default_pipeline.h"
#include "semantic3d/gt_export.h"
#include "synth/sequence.h"
#include "testing.h"
#include "ui/workspace/scene_edit_tool.h"
#include "ui/workspace/small_project_fixture.h"
#include "ui/workspace/stage_runner.h"
#include "ui/workspace/workspace_testing.h"

namespace semap::ui {
namespace {

namespace fs = std::filesystem;
using semap::testing::ScratchDir;

using WorkspaceTest = SmallProjectTest;

TEST_F(WorkspaceTest, OpensTheProjectWithItsLayers) {
  Workspace workspace;
  workspace.SetSynchronous(true);
  QSignalSpy opened(&workspace, &Workspace::Opened);
  QSignalSpy meshes(&workspace, &Workspace::MeshChanged);
  workspace.Open(project());
  EXPECT_EQ(opened.count(), 1);
  EXPECT_EQ(meshes.count(), 1);
  const SceneModel& model = workspace.model();
  EXPECT_EQ(model.num_frames(), 8);
  EXPECT_EQ(model.trajectory_source(), "dataset");  // the stages ran on the given poses
  // Label colouring shows the labelled mesh: fusion, semantic3d, world are offered.
  ASSERT_EQ(model.meshes().size(), 3u);
  ASSERT_NE(workspace.mesh(), nullptr);
  EXPECT_EQ(workspace.mesh()->name, "semantic3d");
  EXPECT_EQ(workspace.mesh()->coloring, MeshColoring::kLabel);
  EXPECT_GT(workspace.mesh()->mesh->num_faces(), 1000u);
  EXPECT_EQ(workspace.mesh()->colors.colors.size(), workspace.mesh()->mesh->num_faces());
  ASSERT_NE(workspace.ground_map(), nullptr);
  ASSERT_NE(workspace.octree(), nullptr);
  EXPECT_GT(workspace.voxels().centres.size(), 100u);
  EXPECT_FALSE(workspace.loading());
  EXPECT_EQ(workspace.load_seconds().count("octree"), 1u);

  // The fused mesh by RGB: recoloured per vertex.
  ViewState view = workspace.view();
  view.mesh = "fusion";
  view.coloring = MeshColoring::kRgb;
  workspace.SetView(view);
  EXPECT_EQ(workspace.mesh()->name, "fusion");
  EXPECT_FALSE(workspace.mesh()->colors.per_face);
  EXPECT_EQ(workspace.mesh()->colors.colors.size(), workspace.mesh()->mesh->num_vertices());
  // A mesh the project does not have is an error naming the ones it has.
  view.mesh = "octree";
  EXPECT_NE(semap::testing::ErrorOf([&] { workspace.SetView(view); }).find("fusion"),
            std::string::npos);

  // Opening what is not there keeps the project open.
  EXPECT_THROW(workspace.Open(*dir_ / "nowhere"), Error);
  EXPECT_EQ(workspace.model().source(), project());
}

TEST_F(WorkspaceTest, SwitchesFramesAndComposesTheImageView) {
  Workspace workspace;
  workspace.SetSynchronous(true);
  workspace.Open(project());
  QSignalSpy frames(&workspace, &Workspace::FrameChanged);
  workspace.SetFrame(3);
  ASSERT_NE(workspace.frame(), nullptr);
  EXPECT_EQ(workspace.frame()->index, 3);
  EXPECT_EQ(workspace.frame()->left.size(), cv::Size(310, 94));
  EXPECT_FALSE(workspace.frame()->pred_depth.empty());  // the depth stage's map
  EXPECT_FALSE(workspace.frame()->gt_labels.empty());
  EXPECT_EQ(workspace.ComposedFrame().size(), cv::Size(310, 94));
  workspace.SetFrame(100);  // clamped to the last frame
  EXPECT_EQ(workspace.current_frame(), 7);
  ASSERT_EQ(frames.count(), 2);
  EXPECT_EQ(frames.at(1).at(0).toInt(), 7);
  // Ground truth above the prediction: two images stacked, and the lower one maps back.
  ViewState view = workspace.view();
  view.image.side_by_side = true;
  workspace.SetView(view);
  EXPECT_EQ(workspace.ComposedFrame().rows, 3 * 94);  // and the error map
  EXPECT_EQ(workspace.FramePixelAt({10, 94 + 20}), cv::Point(10, 20));

  // The inspect tool reports the pixel under a click.
  QSignalSpy messages(&workspace, &Workspace::Message);
  ImageInput click;
  click.pixel = {155, 80};
  EXPECT_TRUE(workspace.tool().OnImage(click));
  ASSERT_EQ(messages.count(), 1);
  EXPECT_TRUE(messages.at(0).at(0).toString().contains("ground truth: "))
      << messages.at(0).at(0).toString().toStdString();
}

// Point-to-point measuring (issue 23): two clicks on the mesh place two markers and report
// their distance; a third moves the pair on; Escape removes them.
TEST_F(WorkspaceTest, TwoPicksMeasureTheDistanceBetweenThem) {
  Workspace workspace;
  workspace.SetSynchronous(true);
  workspace.Open(project());
  ASSERT_NE(workspace.mesh(), nullptr);
  QSignalSpy messages(&workspace, &Workspace::Message);
  QSignalSpy markers(&workspace, &Workspace::MarkersChanged);
  const auto pick = [&](const Vec3& point) {
    ScenePick p;
    p.kind = ScenePick::Kind::kMeshFace;
    p.face = 0;
    p.point = point;
    EXPECT_TRUE(workspace.tool().OnScenePick(p));
    return messages.takeLast().at(0).toString().toStdString();
  };
  EXPECT_EQ(pick({1, 0, 2}).find("from the previous pick"), std::string::npos);
  ASSERT_EQ(workspace.markers().size(), 1u);
  EXPECT_NE(pick({4, 0, 6}).find("; 5.00 m from the previous pick"), std::string::npos);
  ASSERT_EQ(workspace.markers().size(), 2u);
  EXPECT_NE(pick({4, 12, 6}).find("; 12.00 m from the previous pick"), std::string::npos);
  EXPECT_EQ(workspace.markers(), (std::vector<Vec3>{{4, 0, 6}, {4, 12, 6}}));
  // Nothing under the cursor places no marker.
  ScenePick nothing;
  EXPECT_TRUE(workspace.tool().OnScenePick(nothing));
  EXPECT_EQ(workspace.markers().size(), 2u);
  EXPECT_TRUE(workspace.tool().OnKey(Qt::Key_Escape, false));
  EXPECT_TRUE(workspace.markers().empty());
  EXPECT_FALSE(workspace.tool().OnKey(Qt::Key_Escape, false));  // nothing left to clear
  EXPECT_EQ(markers.count(), 4);
}

// The camera follows the frames when asked: behind the vehicle, or through its camera.
TEST_F(WorkspaceTest, TheCameraFollowsTheVehicleWhenAsked) {
  Workspace workspace;
  workspace.SetSynchronous(true);
  workspace.Open(project());
  EXPECT_FALSE(workspace.FollowCamera());  // free by default
  ViewState view = workspace.view();
  view.follow = CameraFollow::kChase;
  workspace.SetView(view);
  workspace.SetFrame(5);
  const Pose& pose = workspace.model().trajectory()[5];
  ASSERT_TRUE(workspace.FollowCamera());
  EXPECT_LT((workspace.FollowCamera()->position - ChaseCamera(pose).position).norm(), 1e-12);
  view.follow = CameraFollow::kFirstPerson;
  workspace.SetView(view);
  ASSERT_TRUE(workspace.FollowCamera());
  EXPECT_LT((workspace.FollowCamera()->position - pose.translation()).norm(), 1e-9);
}

TEST_F(WorkspaceTest, LoadsTheOctreeInTheBackgroundAndCancels) {
  Workspace workspace;
  QSignalSpy finished(&workspace, &Workspace::LoadFinished);
  workspace.Open(project());  // the mesh and the octree load in the background
  EXPECT_TRUE(workspace.loading());
  EXPECT_EQ(workspace.octree(), nullptr);
  workspace.CancelLoads();
  while (workspace.loading()) ASSERT_TRUE(finished.wait(20000));
  ASSERT_EQ(finished.count(), 2);
  for (const auto& call : finished) EXPECT_EQ(call.at(1).toString(), "cancelled");
  EXPECT_EQ(workspace.octree(), nullptr);  // a cancelled load leaves the layer as it was
  EXPECT_EQ(workspace.mesh(), nullptr);

  // Loading again finishes, in the background, with progress.
  QSignalSpy voxels(&workspace, &Workspace::VoxelsChanged);
  finished.clear();
  workspace.Reload();
  while (workspace.loading()) ASSERT_TRUE(finished.wait(20000));
  for (const auto& call : finished)
    EXPECT_EQ(call.at(1).toString(), "") << call.at(0).toString().toStdString();
  ASSERT_NE(workspace.octree(), nullptr);
  EXPECT_GE(voxels.count(), 1);
  EXPECT_GT(workspace.voxels().centres.size(), 100u);
  ASSERT_NE(workspace.mesh(), nullptr);

  // A cancelled read stops inside the file, not after it.
  Progress cancelled;
  cancelled.Cancel();
  if (workspace.octree()->Stats()["leaves"].get<std::int64_t>() > (1 << 16)) {
    EXPECT_THROW(SemanticOctree::Read(*workspace.model().octree_file(), cancelled), Cancelled);
  }
}

TEST_F(WorkspaceTest, TheStageRunnerRerunsNothingWithTheProjectsOwnOptions) {
  const PipelineConfig config = ProjectRunConfig(project());
  EXPECT_TRUE(config.given_poses);
  EXPECT_EQ(config.octree.max_depth_m, 12);
  StageRunner runner;
  QSignalSpy finished(&runner, &StageRunner::Finished);
  runner.Start(QString::fromStdString((*dir_ / "dataset").string()),
               QString::fromStdString(project().string()), {}, config);
  ASSERT_TRUE(finished.wait(60000));
  ASSERT_TRUE(finished.at(0).at(0).toBool()) << finished.at(0).at(1).toString().toStdString();
  ASSERT_TRUE(runner.summary());
  for (const StageOutcome& stage : runner.summary()->stages) {
    EXPECT_TRUE(stage.reused) << stage.name << " ran again";
  }
}

// Edit > Edit the scene on a synthetic project: a click selects a car, Shift+Right moves it a
// metre, R turns it, Delete removes it, each one undoable edit saved in the project; the
// re-render writes the edited dataset.
TEST_F(WorkspaceTest, EditsTheSyntheticSceneWithTheToolAndReRendersIt) {
  Workspace workspace;
  workspace.SetSynchronous(true);
  workspace.Open(project());
  workspace.StartSceneEdit();
  SceneEditSession* session = workspace.scene_edit();
  ASSERT_NE(session, nullptr);
  EXPECT_TRUE(session->synthetic());
  EXPECT_EQ(workspace.tool().name(), "edit scene");
  EXPECT_EQ(workspace.mesh()->mesh, session->mesh());
  // The first vehicle and one of its faces: a click on it selects it.
  const auto vehicle = std::find_if(session->instances().begin(), session->instances().end(),
                                    [](const MeshInstance& m) { return m.vehicle; });
  ASSERT_NE(vehicle, session->instances().end());
  const uint32_t id = vehicle->id;
  const Eigen::Vector3d lo = vehicle->lo;
  const auto& faces = session->mesh()->face_instances;
  ScenePick pick;
  pick.kind = ScenePick::Kind::kMeshFace;
  pick.face = static_cast<int>(std::find(faces.begin(), faces.end(), id) - faces.begin());
  ASSERT_TRUE(workspace.tool().OnScenePick(pick));
  EXPECT_EQ(session->selected(), id);
  ASSERT_TRUE(workspace.tool().OnKey(Qt::Key_Right, true));
  EXPECT_NEAR(session->Find(id)->lo.x() - lo.x(), 1.0, 1e-4);
  EXPECT_NEAR(session->Find(id)->lo.z() - lo.z(), 0.0, 1e-4);
  ASSERT_TRUE(workspace.tool().OnKey(Qt::Key_Up, false));
  EXPECT_NEAR(session->Find(id)->lo.z() - lo.z(), 0.1, 1e-4);
  const ProjectLayout layout(project());
  const auto saved = [&] { return SceneEdits::Load(layout.EditedMeshEdits()).edits.size(); };
  EXPECT_EQ(saved(), 2u);
  session->Undo();
  EXPECT_NEAR(session->Find(id)->lo.z() - lo.z(), 0.0, 1e-4);
  EXPECT_NEAR(session->Find(id)->lo.x() - lo.x(), 1.0, 1e-4);  // replayed from the start
  EXPECT_EQ(saved(), 1u);
  // Reopened, the session replays the project's edits.
  workspace.StopSceneEdit();
  EXPECT_EQ(workspace.scene_edit(), nullptr);
  EXPECT_EQ(workspace.tool().name(), "inspect");
  workspace.StartSceneEdit();
  session = workspace.scene_edit();
  EXPECT_NEAR(session->Find(id)->lo.x() - lo.x(), 1.0, 1e-4);
  session->Select(id);
  ASSERT_TRUE(workspace.tool().OnKey(Qt::Key_Delete, false));
  EXPECT_EQ(session->Find(id), nullptr);
  EXPECT_FALSE(session->selected());
  // Re-render: the edited dataset, where the car is gone from every frame's ground truth.
  QSignalSpy rendered(&workspace, &Workspace::SceneReRendered);
  workspace.ReRenderGroundTruth();
  ASSERT_EQ(rendered.count(), 1);
  const Dataset edited = Dataset::Open(layout.EditedDataset());
  EXPECT_EQ(edited.size(), 8);
  for (int f = 0; f < edited.size(); ++f) {
    EXPECT_EQ(cv::countNonZero(ReadImage(*edited.frames()[f].gt_instances) == id), 0) << f;
  }
  workspace.StopSceneEdit();
  fs::remove_all(layout.EditedMeshEdits().parent_path());
}

// On a reconstructed scene (the project's labelled mesh), the vehicles are its connected parts;
// a deleted one is re-exported out of every frame.
TEST_F(WorkspaceTest, EditsTheLabelledMeshAndReExportsIt) {
  Workspace workspace;
  workspace.SetSynchronous(true);
  workspace.Open(project());
  const ProjectLayout layout(project());
  SceneEditSetup setup;
  setup.project = project();
  setup.labels = workspace.model().labels();
  setup.mesh = layout.LabelledMesh();
  setup.dataset = workspace.model().dataset();
  setup.poses = workspace.model().trajectory();
  workspace.StartSceneEdit(setup);
  SceneEditSession* session = workspace.scene_edit();
  ASSERT_FALSE(session->synthetic());
  const auto vehicle = std::max_element(
      session->instances().begin(), session->instances().end(),
      [](const MeshInstance& a, const MeshInstance& b) { return a.faces < b.faces; });
  ASSERT_NE(vehicle, session->instances().end());
  ASSERT_TRUE(vehicle->vehicle);
  const uint32_t id = vehicle->id;
  SceneEdit edit;
  edit.op = SceneEdit::Op::kDelete;
  edit.instance = id;
  std::string message;
  ASSERT_TRUE(session->Apply(edit, &message)) << message;
  EXPECT_EQ(session->Find(id), nullptr);
  edit.instance = 60000;
  EXPECT_FALSE(session->Apply(edit, &message));
  EXPECT_EQ(message, "unknown instance 60000 (semap edit-mesh --list)");
  QSignalSpy rendered(&workspace, &Workspace::SceneReRendered);
  workspace.ReRenderGroundTruth();
  ASSERT_EQ(rendered.count(), 1);
  EXPECT_TRUE(fs::exists(layout.EditedMesh()));
  const GtExportLayout exported(layout.EditedExport());
  for (int f = 0; f < 8; ++f) {
    EXPECT_EQ(cv::countNonZero(ReadImage(exported.Instances(f)) == id), 0) << f;
  }
  workspace.StopSceneEdit();
  fs::remove_all(layout.EditedMeshEdits().parent_path());
}

// The drag's ground point: a camera 1.65 m above the road looking along +z sees the road
// 10 m ahead where the ray through the pixel falls 1.65 / 10 * fx below the principal point.
TEST(SceneEditTool, TheRayThroughAPixelMeetsTheGround) {
  PinholeCamera camera;
  camera.fx = camera.fy = 500;
  camera.cx = 320;
  camera.cy = 240;
  camera.width = 640;
  camera.height = 480;
  Pose world_from_cam = Pose::Identity();
  world_from_cam.translation() = Eigen::Vector3d(2, -1.65, 5);
  const auto hit = RayOnGround(camera, world_from_cam, {320, 240 + 500 * 1.65 / 10}, 0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_TRUE(hit->isApprox(Eigen::Vector3d(2, 0, 15), 1e-9)) << hit->transpose();
  EXPECT_FALSE(RayOnGround(camera, world_from_cam, {320, 100}, 0).has_value());  // sky
}

}  // namespace
// Issue 18: labelling one frame pre-labels its neighbours through the fused mesh; frames that
// already have labels keep them.
TEST_F(WorkspaceTest, OneLabelledFramePreLabelsItsNeighbours) {
  const fs::path copy = *dir_ / "prelabel";
  fs::copy(project(), copy, fs::copy_options::recursive);
  Workspace workspace;
  workspace.SetSynchronous(true);
  workspace.Open(copy);
  workspace.SetFrame(3);
  workspace.StartAnnotation(MakeAnnotationSetup(copy, "", "gt", {}));
  AnnotationSession& session = *workspace.annotation();
  ASSERT_EQ(session.index(), 3);
  LabelOp dab;  // a change, so that frame 3 has saved hand labels: its ground truth, and a dab
  dab.points = {{10, 10}};
  dab.label = 0;
  session.Apply(dab);
  // Frame 5 was labelled already: it keeps its labels.
  ASSERT_TRUE(session.Open(5));
  session.Apply(dab);
  const cv::Mat labelled_before = session.annotation().labels.clone();
  ASSERT_TRUE(session.Open(3));
  EXPECT_EQ(workspace.PrelabelNeighbours(2), 3);  // frames 1, 2, 4
  for (const int f : {1, 2, 4}) EXPECT_EQ(session.status(f), FrameStatus::kInProgress) << f;
  EXPECT_EQ(session.status(0), FrameStatus::kEmpty);
  // The pre-labels agree with frame 4's ground truth where they label.
  const auto pre = session.store().Read(session.frame_info(4).stem);
  ASSERT_TRUE(pre);
  const cv::Mat truth = ReadImage(*workspace.model().dataset()->frames()[4].gt_labels);
  const cv::Mat labelled = pre->labels != session.labels().void_id();
  const int n = cv::countNonZero(labelled);
  // Measured: 13.9 % of frame 4 labelled (a quarter-size frame of an 8-frame mesh), 99.0 % of
  // it right (the rest on the fused mesh's edges).
  EXPECT_GT(n, static_cast<int>(truth.total() / 10));
  EXPECT_GT(cv::countNonZero(labelled & (pre->labels == truth)), n * 0.97);
  const auto kept = session.store().Read(session.frame_info(5).stem);
  ASSERT_TRUE(kept);
  EXPECT_EQ(cv::countNonZero(kept->labels != labelled_before), 0);
}

}  // namespace semap::ui
