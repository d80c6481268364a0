#include "ui/workspace/mesh_annotation.h"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/core.hpp>

#include "core/error.h"
#include "io/image_io.h"
#include "semantic3d/face_buffer.h"
#include "semantic3d/gt_export.h"
#include "semantic3d/labelled_mesh_io.h"
#include "semantic3d/semantic3d_sequence.h"
#include "small_street.h"
#include "testing.h"
#include "ui/workspace/mesh_tools.h"
#include "ui/workspace/workspace_testing.h"

namespace semap::ui {
namespace {
namespace fs = std::filesystem;
using semap::testing::ScratchDir;

// A small synthetic street; its world mesh (labelled, with instances) is the mesh to label.
class MeshAnnotationTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    CoreTestApp();
    dir_ = new ScratchDir;
    WriteSynthSequence(semap::testing::SmallStreetOptions(3), *dir_ / "world", NullProgress());
  }
  static void TearDownTestSuite() { delete dir_; }
  static ScratchDir* dir_;

  MeshAnnotationSetup Setup(const std::string& project) const {
    const Dataset dataset = Dataset::Open(*dir_ / "world");
    return {.project = *dir_ / project,
            .labels = LabelSet::Load("road13"),
            .source = *dataset.world_mesh(),
            .autosave_ms = 0};
  }
};
ScratchDir* MeshAnnotationTest::dir_ = nullptr;

TEST_F(MeshAnnotationTest, EditsUndoAndSaveToTheProject) {
  MeshAnnotationSession session(Setup("p1"));
  const LabelledMesh world = ReadLabelledMesh(session.opened_from(), session.labels());
  // It starts from the source's own labels and instances.
  EXPECT_EQ(session.annotation().labels, world.mesh.face_labels);
  EXPECT_EQ(session.annotation().instances, world.mesh.face_instances);
  MeshOp fill;
  fill.kind = MeshOp::Kind::kFill;
  fill.face = 0;
  const uint8_t before = session.annotation().labels[0];
  fill.label = before == 6 ? 5 : 6;
  const size_t changed = session.Apply(fill);
  EXPECT_GT(changed, 0U);
  EXPECT_EQ(session.annotation().labels[0], fill.label);
  EXPECT_TRUE(session.dirty());
  session.Undo();
  EXPECT_EQ(session.annotation().labels[0], before);
  session.Redo();
  std::string error;
  ASSERT_TRUE(session.Save(&error)) << error;
  EXPECT_FALSE(session.dirty());
  EXPECT_FALSE(fs::exists(session.layout().AnnotationMeshJournal()));
  // The saved file is the labelled mesh, instances included, and a new session opens it.
  const LabelledMesh saved = ReadLabelledMesh(session.layout().AnnotationMesh(), session.labels());
  EXPECT_EQ(saved.mesh.face_labels, session.annotation().labels);
  EXPECT_EQ(saved.mesh.face_instances, session.annotation().instances);
  MeshAnnotationSession again(Setup("p1"));
  EXPECT_EQ(again.opened_from(), session.layout().AnnotationMesh());
  EXPECT_EQ(again.annotation().labels, session.annotation().labels);
}

// A process killed after its edits loses nothing journalled: the journal replays onto the
// file it was started from (here none yet: the source), lasso results included.
TEST_F(MeshAnnotationTest, AJournalLeftByACrashReplays) {
  const Dataset dataset = Dataset::Open(*dir_ / "world");
  std::vector<uint8_t> labels_after;
  std::string journal;
  {
    MeshAnnotationSession session(Setup("p2"));
    const nlohmann::json script = nlohmann::json::parse(R"([
        {"op": "lasso-faces", "frame": 1, "points": [[0, 60], [160, 60], [160, 119], [0, 119]],
         "label": 4},
        {"op": "box-faces", "min": [-50, -5, 0], "max": [50, 5, 15], "label": 1},
        {"op": "undo"},
        {"op": "plane-faces", "face": 3, "angle_deg": 5, "distance": 0.05, "label": 0},
        {"op": "instances-faces", "label": 2}])");
    const std::vector<MeshOp> ops = ParseMeshScript(script, session, &dataset, "ops.json");
    for (const MeshOp& op : ops) {
      if (!op.needs_view()) {
        session.Apply(op);
        continue;
      }
      MeshView view;
      view.camera = dataset.rig().left;
      view.cam_from_world = LeftCamFromWorld(dataset, dataset.poses()[op.frame]);
      view.face_ids = RenderFaceBuffer(session.mesh(), view.camera, view.cam_from_world, {}).face;
      EXPECT_GT(session.Apply(op, &view), 100U);
    }
    labels_after = session.annotation().labels;
    journal = semap::testing::ReadFile(session.layout().AnnotationMeshJournal());
    // The "crash": the journal survives, the save the destructor makes does not.
    session.Save();
  }
  const ProjectLayout layout(*dir_ / "p2");
  fs::remove(layout.AnnotationMesh());
  std::ofstream(layout.AnnotationMeshJournal(), std::ios::binary) << journal;
  MeshAnnotationSession recovered(Setup("p2"));
  EXPECT_EQ(recovered.recovered(), 5);
  EXPECT_EQ(recovered.annotation().labels, labels_after);
  EXPECT_TRUE(recovered.dirty());
  EXPECT_EQ(recovered.history().undo_count(), 3U);  // lasso, plane, instances; box undone
}

// A script labels the mesh; the export then gives every frame those labels, and the same
// lasso's pixels in its own frame are the lasso's class wherever the mesh is seen.
TEST_F(MeshAnnotationTest, AScriptLabelsTheMeshAndTheExportCarriesItToTheFrames) {
  const Dataset dataset = Dataset::Open(*dir_ / "world");
  MeshAnnotationSession session(Setup("p3"));
  const nlohmann::json script = nlohmann::json::parse(
      R"([{"op": "lasso-faces", "frame": 2, "points": [[100, 70], [220, 70], [220, 110], [100, 110]],
           "label": 9}])");
  const std::vector<MeshOp> ops = ParseMeshScript(script, session, &dataset, "ops.json");
  EXPECT_GT(RunMeshScript(ops, session, &dataset, dataset.poses()), 0U);
  const LabelledMesh labelled =
      ReadLabelledMesh(session.layout().AnnotationMesh(), session.labels());
  const fs::path out = *dir_ / "gt3";
  ExportGroundTruth(dataset, dataset.poses(), labelled.mesh, {2}, GtExportOptions{},
                    session.labels(), {}, out, NullProgress());
  const cv::Mat ids = ReadImage(GtExportLayout(out).Labels(2));
  // Inside the lasso (by the polygon rule: x 100..219, y 70..109) every drawn pixel is 9.
  const cv::Mat inside = ids(cv::Rect(100, 70, 120, 40));
  EXPECT_EQ(cv::countNonZero((inside != 9) & (inside != session.labels().void_id())), 0);
  EXPECT_GT(cv::countNonZero(inside == 9), 120 * 40 / 2);
  // Bad scripts: a frame the dataset lacks, a point outside the image.
  const auto error = [&](const char* text) {
    try {
      ParseMeshScript(nlohmann::json::parse(text), session, &dataset, "bad.json");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(
      error(
          R"([{"op": "lasso-faces", "frame": 9, "points": [[1, 1], [5, 1], [5, 5]], "label": 0}])")
          .find("bad.json: mesh op 0: frame 9 is not one of the 3 frames"),
      std::string::npos);
  EXPECT_NE(error(R"([{"op": "brush-faces", "frame": 0, "points": [[400, 1]], "label": 0}])")
                .find("outside the 320x120 image"),
            std::string::npos);
}

// The box tool's box: the footprint of the two points, standing on the lower one (y is down)
// from the floor clearance up to the height; with Shift reaching as far below.
TEST(DraggedBoxTest, StandsOnTheLowerPointOrReachesBelowIt) {
  MeshToolSettings settings;
  settings.box_height_m = 2;
  settings.box_floor_m = 0.1;
  const Eigen::Vector3d road(1, 1.6, 10), roof(3, 0.2, 14);
  const auto [min, max] = DraggedBox(road, roof, settings, false);
  EXPECT_TRUE(min.isApprox(Eigen::Vector3d(1, 0.2 - 2, 10)));
  EXPECT_TRUE(max.isApprox(Eigen::Vector3d(3, 1.5, 14)));
  const auto [min_below, max_below] = DraggedBox(roof, road, settings, true);
  EXPECT_TRUE(min_below.isApprox(min));
  EXPECT_TRUE(max_below.isApprox(Eigen::Vector3d(3, 3.6, 14)));
}

}  // namespace
}  // namespace semap::ui
