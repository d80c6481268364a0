#include "ui/workspace/annotation_session.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <QCoreApplication>
#include <QSignalSpy>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "io/image_io.h"
#include "testing.h"
#include "ui/workspace/annotation_script.h"
#include "ui/workspace/label_tools.h"
#include "ui/workspace/workspace.h"
#include "ui/workspace/workspace_testing.h"

namespace semap::ui {
namespace {

namespace fs = std::filesystem;
using semap::testing::ErrorOf;
using semap::testing::ScratchDir;

// Three 96x64 street-like images (sky, buildings, road with a car) and their ground truth in
// camvid11, as a plain image folder.
class AnnotationTest : public ::testing::Test {
 protected:
  AnnotationTest() {
    CoreTestApp();
    std::mt19937 rng(3);
    for (int i = 0; i < 3; ++i) {
      cv::Mat image(64, 96, CV_8UC3), gt(64, 96, CV_8UC1);
      image.rowRange(0, 20).setTo(cv::Scalar(200, 180, 160));  // sky
      gt.rowRange(0, 20).setTo(0);
      image.rowRange(20, 40).setTo(cv::Scalar(40, 40, 140));  // building
      gt.rowRange(20, 40).setTo(1);
      image.rowRange(40, 64).setTo(cv::Scalar(90, 90, 90));  // road
      gt.rowRange(40, 64).setTo(3);
      const cv::Rect car(20 + 10 * i, 36, 24, 14);
      image(car).setTo(cv::Scalar(160, 20, 20));
      gt(car).setTo(8);
      cv::Mat noise(image.size(), CV_8UC3);
      cv::randu(noise, 0, 12);
      image += noise;
      const std::string stem = "0001TP_00" + std::to_string(1000 + 30 * i);
      WriteImage(dir_ / "images" / (stem + ".png"), image);
      WriteImage(dir_ / "gt" / (stem + ".png"), gt);
    }
  }

  AnnotationSetup Setup(const std::string& from = "empty", int autosave_ms = 0) const {
    AnnotationSetup setup =
        MakeAnnotationSetup(dir_ / "images", "camvid11", from, dir_ / "project", dir_ / "gt");
    setup.autosave_ms = autosave_ms;
    return setup;
  }

  static LabelOp Brush(std::vector<cv::Point2d> points, double radius, int label) {
    LabelOp op;
    op.points = std::move(points);
    op.radius = radius;
    op.label = label;
    return op;
  }

  ScratchDir dir_;
};

TEST_F(AnnotationTest, EditsUndoRedoAndSavesAtomically) {
  AnnotationSession session(Setup("gt"));
  ASSERT_EQ(session.num_frames(), 3);
  EXPECT_EQ(session.frame_info(1).stem, "0001TP_001030");
  ASSERT_TRUE(session.Open(0));
  const cv::Mat start = session.annotation().labels.clone();
  EXPECT_EQ(start.at<uint8_t>(50, 5), 3);  // started from the ground truth
  QSignalSpy changed(&session, &AnnotationSession::Changed);
  session.Apply(Brush({{5, 50}}, 3, 4));  // pavement
  EXPECT_EQ(session.annotation().labels.at<uint8_t>(50, 5), 4);
  EXPECT_TRUE(session.dirty());
  ASSERT_EQ(changed.count(), 1);
  EXPECT_EQ(changed.at(0).at(0).toRect(), QRect(2, 47, 7, 7));  // the dab's bounding box
  session.Undo();
  EXPECT_EQ(cv::countNonZero(session.annotation().labels != start), 0);
  session.Redo();
  EXPECT_EQ(session.annotation().labels.at<uint8_t>(50, 5), 4);
  EXPECT_EQ(session.status(0), FrameStatus::kInProgress);
  ASSERT_TRUE(session.Save());
  EXPECT_FALSE(session.dirty());
  EXPECT_TRUE(fs::exists(session.store().layout().AnnotationLabels("0001TP_001000")));
  EXPECT_FALSE(fs::exists(session.store().layout().AnnotationJournal("0001TP_001000")));
  // Moving to another frame saves the open one; a new session finds the saved labels.
  session.Apply(Brush({{90, 60}}, 2, 4));
  ASSERT_TRUE(session.Open(1));
  AnnotationSession again(Setup("empty"));
  ASSERT_TRUE(again.Open(0));
  EXPECT_EQ(again.annotation().labels.at<uint8_t>(60, 90), 4);
  EXPECT_EQ(again.NextUnfinished(0), 1);
  again.SetStatus(0, FrameStatus::kDone);
  EXPECT_EQ(again.StatusCounts()[static_cast<int>(FrameStatus::kDone)], 1);
}

TEST_F(AnnotationTest, AStrokeIsOneStepAndOneJournalLine) {
  AnnotationSession session(Setup());
  ASSERT_TRUE(session.Open(0));
  LabelOp whole = Brush({{10, 10}}, 2, 1);
  session.ApplyPart(whole, 77);
  for (const cv::Point2d p : {cv::Point2d(20, 12), cv::Point2d(30, 14)}) {
    LabelOp part = whole;
    part.points = {whole.points.back(), p};
    whole.points.push_back(p);
    session.ApplyPart(part, 77);
  }
  session.FinishStroke(whole);
  EXPECT_EQ(session.history().undo_count(), 1u);
  const std::vector<LabelOp> journal = session.store().ReadJournal(session.frame_info(0).stem);
  ASSERT_EQ(journal.size(), 1u);
  EXPECT_EQ(journal[0].points.size(), 3u);
  session.Undo();
  EXPECT_EQ(cv::countNonZero(session.annotation().labels != 11), 0);  // all void again
}

// 1,000 random operations (brush, eraser, polygon, flood, superpixel, undo, redo) on a frame
// equal a replay of the surviving ones: the steps left on the undo history, applied in order
// from the frame's start, give the same labels and instances byte for byte.
TEST_F(AnnotationTest, RandomOperationsEqualAReplayOfTheSurvivingOnes) {
  AnnotationSession session(Setup("gt"));
  ASSERT_TRUE(session.Open(2));
  const FrameAnnotation start = {session.annotation().labels.clone(),
                                 session.annotation().instances.clone()};
  std::mt19937 rng(11);
  auto point = [&] { return cv::Point2d(rng() % 96, rng() % 64); };
  std::vector<LabelOp> timeline;  // the ops still on the history, in order
  std::size_t position = 0;
  for (int i = 0; i < 1000; ++i) {
    const int pick = static_cast<int>(rng() % 10);
    if (pick == 8 && session.history().CanUndo()) {
      session.Undo();
      --position;
      continue;
    }
    if (pick == 9 && session.history().CanRedo()) {
      session.Redo();
      ++position;
      continue;
    }
    LabelOp op;
    op.label = static_cast<int>(rng() % 11);
    op.instance = static_cast<int>(rng() % 4);
    switch (rng() % 5) {
      case 0:
        op = Brush({point(), point()}, 1 + rng() % 6, op.label);
        break;
      case 1:
        op.kind = LabelOp::Kind::kErase;
        op.points = {point()};
        op.radius = 3;
        break;
      case 2:
        op.kind = LabelOp::Kind::kPolygon;
        op.points = {point(), point(), point(), point()};
        break;
      case 3:
        op.kind = LabelOp::Kind::kFlood;
        op.points = {point()};
        break;
      default:
        op.kind = LabelOp::Kind::kSuperpixel;
        op.points = {point()};
        op.scale = static_cast<SuperpixelScale>(rng() % 3);
        break;
    }
    if (rng() % 4 == 0) op.protection = {Protection::Mode::kVoidOnly, 0};
    const std::size_t before = session.history().undo_count();
    session.Apply(op);
    if (session.history().undo_count() > before) {  // an op that changed nothing is no step
      timeline.resize(position);
      timeline.push_back(op);
      ++position;
    }
  }
  ASSERT_EQ(session.history().undo_count(), position);
  // The replay, straight through the engine.
  struct Inputs : LabelOpInputs {
    AnnotationSession& s;
    explicit Inputs(AnnotationSession& session) : s(session) {}
    const cv::Mat& Superpixels(SuperpixelScale scale) override { return s.Superpixels(scale); }
    const cv::Mat* Source(const std::string& name) override { return s.Source(name); }
  } inputs(session);
  FrameAnnotation replay = {start.labels.clone(), start.instances.clone()};
  for (std::size_t i = 0; i < position; ++i) {
    const LabelEdit edit = ComputeEdit(replay, timeline[i], session.labels(), inputs);
    edit.labels.Apply(replay.labels);
    edit.instances.Apply(replay.instances);
  }
  EXPECT_EQ(cv::countNonZero(replay.labels != session.annotation().labels), 0);
  EXPECT_EQ(cv::countNonZero(replay.instances != session.annotation().instances), 0);
  std::printf("%zu steps survive of 1000 operations; history %zu KB\n", position,
              session.history().bytes() / 1024);
}

// A process killed after its edits were journalled but before a save: the next session
// replays the journal and has every edit.
TEST_F(AnnotationTest, AKilledProcessLosesNothingJournalled) {
  const std::vector<LabelOp> ops = {Brush({{10, 10}, {40, 12}}, 3, 1), Brush({{50, 50}}, 5, 8),
                                    LabelOp{.kind = LabelOp::Kind::kUndo}, Brush({{70, 30}}, 4, 2)};
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    AnnotationSession session(Setup());
    session.Open(1);
    for (const LabelOp& op : ops) session.Apply(op);
    raise(SIGKILL);  // no destructor, no save
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_FALSE(fs::exists(ProjectLayout(dir_ / "project").AnnotationLabels("0001TP_001030")));

  AnnotationSession recovered(Setup());
  QSignalSpy spy(&recovered, &AnnotationSession::Recovered);
  ASSERT_TRUE(recovered.Open(1));
  ASSERT_EQ(spy.count(), 1);
  EXPECT_EQ(spy.at(0).at(1).toInt(), 4);
  EXPECT_TRUE(recovered.dirty());
  // The same ops in a session that was not killed.
  AnnotationSetup elsewhere = Setup();
  elsewhere.project = dir_ / "reference";
  AnnotationSession reference(std::move(elsewhere));
  ASSERT_TRUE(reference.Open(1));
  for (const LabelOp& op : ops) reference.Apply(op);
  EXPECT_EQ(cv::countNonZero(recovered.annotation().labels != reference.annotation().labels), 0);
  EXPECT_EQ(recovered.history().undo_count(), reference.history().undo_count());
}

TEST_F(AnnotationTest, AFailedSaveKeepsTheFrameDirtyAndSaysWhy) {
  AnnotationSession session(Setup());
  ASSERT_TRUE(session.Open(0));
  session.Apply(Brush({{5, 5}}, 2, 0));
  // The labels folder turns into a file: nothing can be written there.
  const fs::path labels_dir = ProjectLayout(dir_ / "project").AnnotationLabelsDir();
  fs::remove_all(labels_dir);
  semap::testing::WriteFile(labels_dir, "not a folder");
  QSignalSpy failed(&session, &AnnotationSession::SaveFailed);
  std::string error;
  EXPECT_FALSE(session.Save(&error));
  EXPECT_TRUE(session.dirty());
  EXPECT_EQ(failed.count(), 1);
  EXPECT_NE(error.find("labels"), std::string::npos) << error;
  EXPECT_FALSE(session.Open(1));  // the open frame cannot be saved: it stays open
  EXPECT_EQ(session.index(), 0);
  fs::remove(labels_dir);
  EXPECT_TRUE(session.Open(1));
}

TEST_F(AnnotationTest, UnsavedChangesAreSavedByTheTimer) {
  AnnotationSession session(Setup("empty", 50));
  ASSERT_TRUE(session.Open(0));
  QSignalSpy saved(&session, &AnnotationSession::Saved);
  session.Apply(Brush({{5, 5}}, 2, 0));
  ASSERT_TRUE(saved.wait(5000));
  EXPECT_FALSE(session.dirty());
}

TEST_F(AnnotationTest, ScriptsAreCheckedWholeAndDoWhatTheToolsDo) {
  AnnotationSetup setup = Setup();
  AnnotationSession session(std::move(setup));
  const auto error = [&](const char* text) {
    return ErrorOf(
        [&] { ParseAnnotationScript(nlohmann::json::parse(text), session, "ops.json"); });
  };
  EXPECT_NE(error(R"({"format": "semap-annotation-script", "version": 1, "frames": [
      {"frame": "0001TP_001000", "ops": [{"op": "flood", "x": 1, "y": 1, "label": 0},
                                         {"op": "spray"}]}]})")
                .find("ops.json: frame 0001TP_001000, op 1: unknown op 'spray'"),
            std::string::npos);
  EXPECT_NE(error(R"({"format": "semap-annotation-script", "version": 1, "frames": [
      {"frame": 1, "ops": [{"op": "brush", "points": [[0, 0], [96, 3]], "label": 2}]}]})")
                .find("frame 0001TP_001030, op 0: point (96"),
            std::string::npos);
  EXPECT_NE(error(R"({"format": "semap-annotation-script", "version": 1, "frames": [
      {"frame": "nope", "ops": []}]})")
                .find("is not one of the frames"),
            std::string::npos);
  EXPECT_NE(error(R"({"format": "semap-annotation-script", "version": 1, "frames": [
      {"frame": 0, "ops": [{"op": "take", "points": [[1, 1]], "source": "prediction"}]}]})")
                .find("takes from prediction labels the frame does not have"),
            std::string::npos);

  const nlohmann::json script = nlohmann::json::parse(R"({
      "format": "semap-annotation-script", "version": 1,
      "frames": [{"frame": "0001TP_001000", "from": "empty",
        "ops": [{"op": "superpixel", "x": 30, "y": 50, "scale": "medium", "label": 3},
                {"op": "brush", "points": [[10, 20], [40, 25]], "radius": 6, "label": 2},
                {"op": "polygon", "points": [[0, 0], [60, 0], [60, 15]], "label": 0},
                {"op": "flood", "x": 90, "y": 60, "label": 5},
                {"op": "undo"}, {"op": "redo"}]}]})");
  const auto frames = ParseAnnotationScript(script, session, "ops.json");
  const fs::path out = dir_ / "out";
  EXPECT_EQ(RunAnnotationScript(frames, session, out), 1);
  const cv::Mat written = ReadImage(out / "index" / "0001TP_001000.png");
  EXPECT_TRUE(fs::exists(out / "color" / "0001TP_001000.png"));
  EXPECT_EQ(ReadImage(out / "instances" / "0001TP_001000.png").type(), CV_16UC1);

  // The same actions with the GUI's tools, driven by pointer events, on the workspace.
  Workspace workspace;
  workspace.SetSynchronous(true);
  workspace.Open(dir_ / "images");
  AnnotationSetup gui = Setup();
  gui.project = dir_ / "gui";
  workspace.StartAnnotation(std::move(gui));
  AnnotationSession& s = *workspace.annotation();
  ASSERT_EQ(s.index(), 0);
  const auto click = [&](Tool& tool, cv::Point2d p,
                         ImageInput::Type type = ImageInput::Type::kPress) {
    ImageInput input;
    input.type = type;
    input.pixel = p;
    tool.OnImage(input);
  };
  s.SetLabel(3);
  SuperpixelTool superpixel(workspace);
  click(superpixel, {30, 50});
  click(superpixel, {30, 50}, ImageInput::Type::kRelease);
  s.SetLabel(2);
  workspace.label_tools().radius = 6;
  BrushTool brush(workspace, BrushTool::Mode::kPaint);
  click(brush, {10, 20});
  click(brush, {40, 25}, ImageInput::Type::kMove);
  click(brush, {40, 25}, ImageInput::Type::kRelease);
  s.SetLabel(0);
  PolygonTool polygon(workspace, false);
  click(polygon, {0, 0});
  click(polygon, {60, 0});
  click(polygon, {60, 15});
  polygon.OnKey(Qt::Key_Return, false);
  s.SetLabel(5);
  FloodTool flood(workspace);
  click(flood, {90, 60});
  s.Undo();
  s.Redo();
  EXPECT_EQ(s.history().undo_count(), 4u);
  EXPECT_EQ(cv::countNonZero(s.annotation().labels != written), 0);
}

}  // namespace
}  // namespace semap::ui
