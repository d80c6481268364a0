// The viewer's bugs found by a new user (issue 23), each reproduced with QTest mouse and key
// events on the real main window under Xvfb (the tests skip without an X server). The scene is
// a small synthetic street made with `semap synth` and `semap run`.

#include <gtest/gtest.h>

#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDialog>
#include <QDockWidget>
#include <QLineEdit>
#include <QListWidget>
#include <QMessageBox>
#include <QMouseEvent>
#include <QPushButton>
#include <QScrollBar>
#include <QSettings>
#include <QSignalSpy>
#include <QSlider>
#include <QSpinBox>
#include <QStandardPaths>
#include <QStatusBar>
#include <QTest>
#include <QTimer>
#include <QWheelEvent>
#include <algorithm>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "gui_testing.h"
#include "io/image_io.h"
#include "io/project.h"
#include "io/scene_edits.h"
#include "semantic3d/semantic3d_sequence.h"
#include "testing.h"
#include "ui/image_view.h"
#include "ui/legend.h"
#include "ui/main_window.h"
#include "ui/map_view.h"
#include "ui/run_dialog.h"
#include "ui/workspace/mesh_coloring.h"
#include "ui/workspace/stage_runner.h"
#include "ui/workspace/view_camera.h"
#include "ui/workspace/view_settings.h"

namespace semap {
namespace {

namespace fs = std::filesystem;

void Semap(const std::string& arguments) {
  const testing::CommandResult r = testing::RunCommand(std::string(SEMAP_BINARY) + " " + arguments);
  ASSERT_EQ(r.exit_code, 0) << arguments << "\n" << r.output;
}

// A synthetic street of 5 frames and a project of it made on the command line, once for the
// suite; a test that changes them works on a copy.
class ViewerGuiTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (std::getenv("DISPLAY") == nullptr) return;
    shared_ = new testing::ScratchDir;
    Semap("synth --frames 5 --out " + (*shared_ / "street").string());
    Semap("run " + (*shared_ / "street").string() + " --out " + (*shared_ / "project").string());
  }
  static void TearDownTestSuite() {
    delete shared_;
    shared_ = nullptr;
  }

  void SetUp() override {
    if (std::getenv("DISPLAY") == nullptr) return;
    render_testing::TestApp();
    QSettings("semap", "viewer").clear();
    window_ = std::make_unique<ui::MainWindow>();
    window_->resize(1400, 900);
    window_->show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(window_.get()));
    // Xvfb has no window manager to activate the window, and shortcuts need an active one.
    QApplication::setActiveWindow(window_.get());
  }

  static fs::path dataset() { return *shared_ / "street"; }
  static fs::path project() { return *shared_ / "project"; }
  // A copy of the dataset without its ground-truth labels.
  fs::path UnlabelledStreet() {
    const fs::path street = dir_ / "street";
    fs::copy(dataset(), street, fs::copy_options::recursive);
    fs::remove_all(street / "sequences/00/gt_labels");
    fs::remove_all(street / "sequences/00/gt_labels_color");
    return street;
  }
  // A copy of the project (its manifest still names the shared dataset).
  fs::path ProjectCopy() {
    fs::copy(project(), dir_ / "project", fs::copy_options::recursive);
    return dir_ / "project";
  }
  ui::Workspace& workspace() { return window_->workspace(); }

  void Open(const fs::path& path) {
    ASSERT_TRUE(window_->OpenPath(QString::fromStdString(path.string())));
    ASSERT_TRUE(QTest::qWaitFor([&] { return !window_->Loading(); }, 30000));
  }

  // The window's widget of type W that `match` accepts.
  template <class W>
  W* Find(const std::function<bool(W*)>& match) {
    for (W* w : window_->findChildren<W*>()) {
      if (match(w)) return w;
    }
    ADD_FAILURE() << "no such widget";
    return nullptr;
  }
  // With SEMAP_SCREENSHOT_DIR set, `widget` as it is now goes to <dir>/<name>.png (the
  // screenshots of docs/viewer.md).
  static void Screenshot(QWidget& widget, const std::string& name) {
    if (const char* dir = std::getenv("SEMAP_SCREENSHOT_DIR")) {
      widget.grab().save(QString::fromStdString((fs::path(dir) / (name + ".png")).string()));
    }
  }
  // A check box reacts to clicks on its box and text, not the stretch beside them.
  static void ClickBox(QCheckBox* box) {
    QTest::mouseClick(box, Qt::LeftButton, {}, QPoint(8, box->height() / 2));
  }
  QAction* Action(const QString& text) {
    return Find<QAction>([&](QAction* a) { return a->text().remove('&') == text; });
  }
  QComboBox* ComboWith(const QString& item) {
    return Find<QComboBox>([&](QComboBox* c) { return c->findText(item) >= 0; });
  }

  // Triggers `action`, which opens the run dialog, and hands the dialog to `use` (which
  // accepts or rejects it).
  void WithRunDialog(QAction* action, const std::function<void(ui::RunDialog&)>& use) {
    bool seen = false;
    QTimer::singleShot(0, [&] {
      auto* dialog = qobject_cast<ui::RunDialog*>(QApplication::activeModalWidget());
      ASSERT_NE(dialog, nullptr) << "no run dialog";
      seen = true;
      EXPECT_TRUE(QTest::qWaitForWindowExposed(dialog));
      QApplication::setActiveWindow(dialog);
      use(*dialog);
      if (dialog->isVisible()) dialog->reject();
    });
    action->trigger();
    EXPECT_TRUE(seen);
  }

  // Waits for the run started from the dialog, then for the reload after it.
  QList<QVariant> WaitForRun(QSignalSpy& finished) {
    EXPECT_TRUE(finished.count() > 0 || finished.wait(120000));
    EXPECT_TRUE(QTest::qWaitFor([&] { return !window_->Loading(); }, 30000));
    return finished.isEmpty() ? QList<QVariant>{} : finished.takeFirst();
  }

  static testing::ScratchDir* shared_;
  testing::ScratchDir dir_;
  std::unique_ptr<ui::MainWindow> window_;
};

testing::ScratchDir* ViewerGuiTest::shared_ = nullptr;

// B1: type 12 in the octree-level box, press Enter, then 4: the level is 12 (and never 1 on the
// way), and 4 toggles the octree layer instead of editing the box.
TEST_F(ViewerGuiTest, OctreeLevelAppliesOnEnterAndTheLayerKeysWorkAfterIt) {
  SEMAP_REQUIRE_DISPLAY();
  Open(project());
  std::vector<int> levels;
  QObject::connect(&workspace(), &ui::Workspace::ViewChanged,
                   [&] { levels.push_back(workspace().view().octree.max_level); });
  auto* spin = Find<QSpinBox>([](QSpinBox* s) { return s->toolTip().startsWith("finest octree"); });
  ASSERT_NE(spin, nullptr);
  spin->setFocus();
  spin->selectAll();
  QTest::keyClicks(spin, "12");
  EXPECT_EQ(workspace().view().octree.max_level, 16);  // nothing applied while typing
  QTest::keyClick(spin, Qt::Key_Return);
  EXPECT_EQ(workspace().view().octree.max_level, 12);
  EXPECT_EQ(std::count(levels.begin(), levels.end(), 1), 0) << "built level 1 on the way";
  const bool shown = workspace().view().visible(ui::SceneLayer::kOctree);
  QWidget* focus = QApplication::focusWidget();
  ASSERT_NE(focus, nullptr);
  EXPECT_NE(focus, spin);
  QTest::keyClick(focus, Qt::Key_4);
  EXPECT_NE(workspace().view().visible(ui::SceneLayer::kOctree), shown);
  EXPECT_EQ(workspace().view().octree.max_level, 12);
}

// B3: the run dialog shows the project's recorded options before anything runs, and a run of
// an up-to-date project has nothing to do (it cannot replace results made with other options).
TEST_F(ViewerGuiTest, RunShowsTheProjectsOwnOptionsAndReplacesNothing) {
  SEMAP_REQUIRE_DISPLAY();
  Open(project());
  WithRunDialog(Action("Run all stages"), [](ui::RunDialog& dialog) {
    const QString text = dialog.text();
    EXPECT_TRUE(text.contains("the options this project was made with")) << text.toStdString();
    EXPECT_TRUE(text.contains("trajectory: visual odometry")) << text.toStdString();
    EXPECT_FALSE(text.contains("REPLACING")) << text.toStdString();
    EXPECT_TRUE(text.contains("nothing to run")) << text.toStdString();
    EXPECT_FALSE(dialog.run_button()->isEnabled());
    EXPECT_TRUE(dialog.folder_edit()->isReadOnly());
  });
  // Forcing one stage says what it replaces.
  WithRunDialog(Action("Run fusion"), [](ui::RunDialog& dialog) {
    ClickBox(dialog.force_check());
    ASSERT_TRUE(dialog.force_check()->isChecked());
    Screenshot(dialog, "viewer_run_dialog");
    EXPECT_TRUE(dialog.run_button()->isEnabled());
    EXPECT_TRUE(dialog.text().contains("fusion: runs")) << dialog.text().toStdString();
  });
}

// B4: cancelling a re-run of the octree keeps the octree on screen and in the manifest.
TEST_F(ViewerGuiTest, CancelKeepsThePreviousOutputsAndTheirLayer) {
  SEMAP_REQUIRE_DISPLAY();
  const fs::path copy = ProjectCopy();
  Open(copy);
  const std::string key = Project::Open(copy).FindStage("octree")->key;
  auto* runner = window_->findChild<ui::StageRunner*>();
  ASSERT_NE(runner, nullptr);
  QSignalSpy finished(runner, &ui::StageRunner::Finished);
  WithRunDialog(Action("Run octree"), [](ui::RunDialog& dialog) {
    ClickBox(dialog.force_check());
    QTest::mouseClick(dialog.run_button(), Qt::LeftButton);
  });
  QTest::mouseClick(Find<QPushButton>([](QPushButton* b) { return b->text() == "Cancel"; }),
                    Qt::LeftButton);
  const QList<QVariant> outcome = WaitForRun(finished);
  ASSERT_EQ(outcome.size(), 2);
  EXPECT_EQ(outcome.at(1).toString(), "cancelled");
  ASSERT_TRUE(workspace().model().octree_file());
  EXPECT_TRUE(Action("Octree voxels")->isEnabled());
  ASSERT_NE(Project::Open(copy).FindStage("octree"), nullptr);
  EXPECT_EQ(Project::Open(copy).FindStage("octree")->key, key);
  EXPECT_FALSE(fs::exists(copy / ProjectLayout::kStaging));
}

// B6: "Run all stages" on a bare dataset without labels takes a new folder name, finishes
// (skipping what needs labels) and opens the project it made.
TEST_F(ViewerGuiTest, RunAllOnABareDatasetMakesAndOpensTheProject) {
  SEMAP_REQUIRE_DISPLAY();
  const fs::path street = UnlabelledStreet();
  Open(street);
  auto* runner = window_->findChild<ui::StageRunner*>();
  QSignalSpy finished(runner, &ui::StageRunner::Finished);
  const fs::path made = dir_ / "new" / "folder";
  WithRunDialog(Action("Run all stages"), [&](ui::RunDialog& dialog) {
    EXPECT_FALSE(dialog.folder_edit()->isReadOnly());
    dialog.folder_edit()->selectAll();
    QTest::keyClicks(dialog.folder_edit(), QString::fromStdString(made.string()));
    EXPECT_TRUE(dialog.text().contains("A new project")) << dialog.text().toStdString();
    EXPECT_TRUE(dialog.run_button()->isEnabled()) << dialog.text().toStdString();
    QTest::mouseClick(dialog.run_button(), Qt::LeftButton);
  });
  const QList<QVariant> outcome = WaitForRun(finished);
  ASSERT_EQ(outcome.size(), 2);
  EXPECT_TRUE(outcome.at(0).toBool()) << outcome.at(1).toString().toStdString();
  ASSERT_TRUE(workspace().model().project_dir());
  EXPECT_EQ(fs::canonical(*workspace().model().project_dir()), fs::canonical(made));
  const Project project = Project::Open(made);
  ASSERT_NE(project.FindStage("semantic3d"), nullptr);
  EXPECT_TRUE(project.FindStage("semantic3d")->summary.contains("skipped"));
  EXPECT_TRUE(project.FindStage("octree") != nullptr);
}

// B7: with the right image chosen the labels overlay does not vanish silently: the view says it
// is of the left camera.
TEST_F(ViewerGuiTest, TheRightImageSaysWhereTheOverlayWent) {
  SEMAP_REQUIRE_DISPLAY();
  Open(project());
  ASSERT_TRUE(QTest::qWaitFor([&] { return workspace().frame() != nullptr; }, 10000));
  QComboBox* side = ComboWith("right");
  ASSERT_NE(side, nullptr);
  side->setFocus();
  QTest::keyClick(side, Qt::Key_Down);
  ASSERT_EQ(side->currentText(), "right");
  ASSERT_EQ(workspace().view().image.side, ui::ImageSide::kRight);
  const cv::Mat shown = workspace().ComposedFrame();
  cv::Mat right = workspace().frame()->right;
  ASSERT_FALSE(right.empty());
  if (right.channels() == 1) cv::cvtColor(right, right, cv::COLOR_GRAY2BGR);
  ASSERT_EQ(shown.size(), right.size());
  const int band = std::min(shown.rows, 40);
  EXPECT_GT(cv::norm(shown.rowRange(0, band), right.rowRange(0, band), cv::NORM_L1), 0)
      << "no notice over the right image";
  EXPECT_EQ(
      cv::norm(shown.rowRange(band, shown.rows), right.rowRange(band, shown.rows), cv::NORM_L1), 0);
}

// B8: choosing a mesh without labels shows the colouring it is drawn with, not "label".
TEST_F(ViewerGuiTest, TheColourBoxShowsTheColouringTheMeshIsDrawnWith) {
  SEMAP_REQUIRE_DISPLAY();
  Open(project());
  QComboBox* mesh = ComboWith("fusion");
  ASSERT_NE(mesh, nullptr);
  QComboBox* coloring = ComboWith("confidence");
  ASSERT_NE(coloring, nullptr);
  mesh->setFocus();
  QTest::keyClick(mesh, Qt::Key_Home);
  for (int i = 0; i < mesh->count() && mesh->currentText() != "fusion"; ++i) {
    QTest::keyClick(mesh, Qt::Key_Down);
  }
  ASSERT_EQ(mesh->currentText(), "fusion");
  ASSERT_TRUE(QTest::qWaitFor(
      [&] {
        return !window_->Loading() && workspace().mesh() && workspace().mesh()->name == "fusion";
      },
      20000));
  EXPECT_EQ(coloring->currentText().toStdString(), MeshColoringName(workspace().mesh()->coloring));
  EXPECT_NE(coloring->currentText(), "label");
}

// B9: the octree's confidence colouring has its ramp in the legend and is remembered.
TEST_F(ViewerGuiTest, OctreeConfidenceHasARampAndIsSaved) {
  SEMAP_REQUIRE_DISPLAY();
  Open(project());
  QComboBox* octree_coloring = Find<QComboBox>([](QComboBox* c) {
    return c->count() == 2 && c->itemText(0) == "label" && c->itemText(1) == "confidence";
  });
  ASSERT_NE(octree_coloring, nullptr);
  if (!workspace().view().visible(ui::SceneLayer::kOctree)) Action("Octree voxels")->trigger();
  octree_coloring->setFocus();
  QTest::keyClick(octree_coloring, Qt::Key_Down);
  ASSERT_TRUE(workspace().view().octree_by_confidence);
  auto* legend = window_->findChild<ui::Legend*>();
  ASSERT_NE(legend, nullptr);
  ASSERT_GT(legend->count(), 0);
  EXPECT_TRUE(legend->item(0)->text().startsWith("confidence ("))
      << legend->item(0)->text().toStdString();
  EXPECT_TRUE(legend->item(0)->text().contains("octree"));
  ASSERT_TRUE(QTest::qWaitFor([&] { return !window_->Loading(); }, 30000));
  Screenshot(*window_, "viewer_octree_confidence");
  window_->close();
  QSettings store("semap", "viewer");
  EXPECT_EQ(ui::ViewSettings::Load(store).octree_coloring, "confidence");
}

// Measuring: two clicks on the street in 3D put two markers there and the status bar says how
// far apart they are; Esc removes them.
TEST_F(ViewerGuiTest, TwoClicksIn3DMeasureADistance) {
  SEMAP_REQUIRE_DISPLAY();
  Open(project());
  QWidget* view = window_->view3d();
  ASSERT_NE(view, nullptr);
  // Clicks where the street is, as a person would: around the middle of the view.
  const QPoint centre(view->width() / 2, view->height() / 2);
  for (int dy = 0; dy < view->height() / 2 && workspace().markers().size() < 2; dy += 25) {
    QTest::mouseClick(view, Qt::LeftButton, {}, centre + QPoint(dy % 50 == 0 ? -40 : 40, dy));
    QTest::qWait(QApplication::doubleClickInterval());  // two clicks, not a double-click
  }
  ASSERT_EQ(workspace().markers().size(), 2u)
      << window_->statusBar()->currentMessage().toStdString();
  const QString status = window_->statusBar()->currentMessage();
  EXPECT_TRUE(status.contains("m from the previous pick")) << status.toStdString();
  const double metres = (workspace().markers()[1] - workspace().markers()[0]).norm();
  EXPECT_TRUE(status.contains(QString::number(metres, 'f', 2))) << status.toStdString();
  Screenshot(*window_, "viewer_measure");
  QTest::keyClick(view, Qt::Key_Escape);
  EXPECT_TRUE(workspace().markers().empty());
}

// A vertical drag tilts the turntable; the street never tips edge-on (the view's up stays the
// road's up, no roll).
TEST_F(ViewerGuiTest, DraggingTheViewKeepsTheRoadUp) {
  SEMAP_REQUIRE_DISPLAY();
  Open(project());
  QWidget* view = window_->view3d();
  ASSERT_NE(view, nullptr);
  const QPoint centre(view->width() / 2, view->height() / 2);
  QTest::mousePress(view, Qt::LeftButton, {}, centre);
  for (int i = 1; i <= 20; ++i) {
    QMouseEvent move(QEvent::MouseMove, centre + QPoint(7 * i, 15 * i), Qt::NoButton,
                     Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(view, &move);
  }
  QTest::mouseRelease(view, Qt::LeftButton, {}, centre + QPoint(140, 300));
  const ui::ViewCamera camera = window_->camera();
  const Vec3 forward = (camera.focal_point - camera.position).normalized();
  EXPECT_GT(camera.view_up.dot(ui::WorldUp()), 0.08);
  EXPECT_NEAR(forward.cross(camera.view_up).dot(ui::WorldUp()), 0, 1e-6);
}

// Issue 18: labelling the 3D model with the mouse and keys in the 3D view. The brush, the lasso,
// the fill and the eyedropper change (or read) the faces under the cursor, Ctrl+Z undoes a
// whole stroke, and stopping saves annotations/mesh_labels.ply.
TEST_F(ViewerGuiTest, LabellingTheMeshWithTheMouse) {
  SEMAP_REQUIRE_DISPLAY();
  const fs::path copy = ProjectCopy();
  Open(copy);
  ASSERT_TRUE(window_->StartMeshLabelling());
  ui::MeshAnnotationSession* session = workspace().mesh_annotation();
  ASSERT_NE(session, nullptr);
  // Seen from frame 2's camera the mesh fills the lower half of the view.
  ui::ViewState first_person = workspace().view();
  first_person.follow = ui::CameraFollow::kFirstPerson;
  workspace().SetView(first_person);
  workspace().SetFrame(2);
  QWidget* view = window_->view3d();
  view->setFocus();
  const auto count = [&](int label) {
    const auto& l = session->annotation().labels;
    return std::count(l.begin(), l.end(), label);
  };
  const auto drag = [&](const std::vector<QPoint>& path) {
    QTest::mousePress(view, Qt::LeftButton, {}, path.front());
    for (const QPoint& p : path) {
      QMouseEvent move(QEvent::MouseMove, p, Qt::NoButton, Qt::LeftButton, Qt::NoModifier);
      QApplication::sendEvent(view, &move);
    }
    QTest::mouseRelease(view, Qt::LeftButton, {}, path.back());
  };
  const QPoint centre(view->width() / 2, view->height() * 3 / 4);
  const int pavement = 4;  // road13: key 5
  const auto before = count(pavement);
  QTest::keyClick(view, Qt::Key_5);
  EXPECT_EQ(session->label(), pavement);
  QTest::keyClick(view, Qt::Key_B);
  std::vector<QPoint> stroke;
  for (int i = -10; i <= 10; ++i) stroke.push_back(centre + QPoint(12 * i, 0));
  drag(stroke);
  const auto painted = count(pavement);
  EXPECT_GT(painted, before + 50);
  Screenshot(*window_, "mesh_labelling");
  // One stroke, one undo step.
  QTest::keyClick(view, Qt::Key_Z, Qt::ControlModifier);
  EXPECT_EQ(count(pavement), before);
  QTest::keyClick(view, Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
  EXPECT_EQ(count(pavement), painted);
  // The lasso: an outline around the view's centre, class 10 (key 0).
  QTest::keyClick(view, Qt::Key_0);
  QTest::keyClick(view, Qt::Key_P);
  const int w = view->width() / 6, h = view->height() / 10;
  std::vector<QPoint> outline;
  for (int i = 0; i <= 10; ++i) outline.push_back(centre + QPoint(-w + 2 * w * i / 10, -h));
  for (int i = 0; i <= 10; ++i) outline.push_back(centre + QPoint(w, -h + 2 * h * i / 10));
  for (int i = 0; i <= 10; ++i) outline.push_back(centre + QPoint(w - 2 * w * i / 10, h));
  drag(outline);
  EXPECT_GT(count(9), 50);
  Screenshot(*window_, "mesh_labelling_lasso");
  // The eyedropper takes the class under the cursor: the lasso's, at the centre.
  QTest::keyClick(view, Qt::Key_1);
  QTest::keyClick(view, Qt::Key_I);
  QTest::mouseClick(view, Qt::LeftButton, {}, centre + QPoint(w / 2, 0));
  EXPECT_EQ(session->label(), 9);
  // Fill with class 1 from there: every connected face of the lasso's class.
  QTest::keyClick(view, Qt::Key_2);
  QTest::keyClick(view, Qt::Key_F);
  const auto lassoed = count(9);
  QTest::mouseClick(view, Qt::LeftButton, {}, centre + QPoint(w / 2, 0));
  EXPECT_LT(count(9), lassoed);
  // Hiding a class (X) stops drawing it, and the brush no longer takes it.
  QTest::keyClick(view, Qt::Key_0);
  QTest::keyClick(view, Qt::Key_X);
  const auto shop_signs = count(9);
  ASSERT_GT(shop_signs, 0);
  EXPECT_EQ(workspace().mesh()->mesh->num_faces(), session->mesh().num_faces() - shop_signs);
  QTest::keyClick(view, Qt::Key_2);
  QTest::keyClick(view, Qt::Key_B);
  const auto buildings = count(1);
  drag(outline);
  EXPECT_EQ(count(9), shop_signs);
  EXPECT_GT(count(1), buildings);  // what the hidden faces covered
  QTest::keyClick(view, Qt::Key_X, Qt::ShiftModifier);
  EXPECT_EQ(workspace().mesh()->mesh->num_faces(), session->mesh().num_faces());
  // The box (O): a drag with Shift across the ground, from near left to far right, takes the
  // faces in the world box over it, the ground included, shown while dragging; one undo step.
  QTest::keyClick(view, Qt::Key_8);
  QTest::keyClick(view, Qt::Key_O);
  const int boxed_label = session->label();
  const auto unboxed = count(boxed_label);
  const std::vector<QPoint> diagonal = {centre + QPoint(-w, h), centre, centre + QPoint(w, -h)};
  QTest::mousePress(view, Qt::LeftButton, Qt::ShiftModifier, diagonal.front());
  for (const QPoint& p : diagonal) {
    QMouseEvent move(QEvent::MouseMove, p, Qt::NoButton, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(view, &move);
  }
  EXPECT_EQ(workspace().tool().ScenePreview().segments.size(), 12u);
  Screenshot(*window_, "mesh_labelling_box");
  QTest::mouseRelease(view, Qt::LeftButton, {}, diagonal.back());
  EXPECT_GT(count(boxed_label), unboxed + 50);
  EXPECT_TRUE(workspace().tool().ScenePreview().segments.empty());
  QTest::keyClick(view, Qt::Key_Z, Qt::ControlModifier);
  EXPECT_EQ(count(boxed_label), unboxed);
  // Ctrl + drag turns the view and labels nothing.
  ui::ViewState free = workspace().view();
  free.follow = ui::CameraFollow::kFree;
  workspace().SetView(free);
  const auto labels = session->annotation().labels;
  const ui::ViewCamera camera = window_->camera();
  QTest::mousePress(view, Qt::LeftButton, Qt::ControlModifier, centre);
  for (int i = 1; i <= 10; ++i) {
    QMouseEvent move(QEvent::MouseMove, centre + QPoint(10 * i, 0), Qt::NoButton, Qt::LeftButton,
                     Qt::NoModifier);
    QApplication::sendEvent(view, &move);
  }
  QTest::mouseRelease(view, Qt::LeftButton, {}, centre + QPoint(100, 0));
  EXPECT_EQ(session->annotation().labels, labels);
  EXPECT_GT((window_->camera().position - camera.position).norm(), 0.1);
  // Stopping saves the labelled mesh into the project.
  Action("Stop labelling the 3D model")->trigger();
  EXPECT_EQ(workspace().mesh_annotation(), nullptr);
  EXPECT_TRUE(fs::exists(ProjectLayout(copy).AnnotationMesh()));
}

// Scene > Edit the scene: a click on a car selects it (drawn highlighted), Shift+Right moves it
// a metre, Delete removes it and Ctrl+Z brings it back, each one saved edit; the re-render runs
// in the background and shows the frame before and after.
TEST_F(ViewerGuiTest, EditingTheSceneWithTheMouseAndKeys) {
  SEMAP_REQUIRE_DISPLAY();
  const fs::path copy = ProjectCopy();
  Open(copy);
  Action("Edit the scene")->trigger();
  ui::SceneEditSession* session = workspace().scene_edit();
  ASSERT_NE(session, nullptr);
  ui::ViewState first_person = workspace().view();
  first_person.follow = ui::CameraFollow::kFirstPerson;
  first_person.layers = {true,  false, false,
                         false, false, false};  // the scene alone: no frustum in front
  workspace().SetView(first_person);
  workspace().SetFrame(1);
  QWidget* view = window_->view3d();
  view->setFocus();
  // The nearest vehicle whose centre the view shows, and where it shows it.
  const double ratio = view->devicePixelRatioF();
  const int width = static_cast<int>(view->width() * ratio);
  const int height = static_cast<int>(view->height() * ratio);
  const auto [camera, world_from_cam] = ui::PinholeOfView(window_->camera(), width, height);
  uint32_t car = 0;
  QPoint at;
  double nearest = 1e9;
  for (const MeshInstance& m : session->instances()) {
    const Eigen::Vector3d centre = world_from_cam.inverse() * ((m.lo + m.hi) / 2);
    if (!m.vehicle || centre.z() < 2 || centre.z() > nearest) continue;
    const Vec2 pixel = camera.Project(centre);
    if (pixel.x() < 10 || pixel.y() < 10 || pixel.x() > width - 10 || pixel.y() > height - 10) {
      continue;
    }
    nearest = centre.z();
    car = m.id;
    at = QPoint(static_cast<int>(pixel.x() / ratio), static_cast<int>(pixel.y() / ratio));
  }
  ASSERT_GT(car, 0u);
  QTest::mouseClick(view, Qt::LeftButton, {}, at);
  EXPECT_EQ(session->selected(), car);
  Screenshot(*window_, "scene_edit_selected");
  const double x = session->Find(car)->lo.x();
  QTest::keyClick(view, Qt::Key_Right, Qt::ShiftModifier);
  EXPECT_NEAR(session->Find(car)->lo.x() - x, 1.0, 1e-4);
  QTest::keyClick(view, Qt::Key_Delete);
  EXPECT_EQ(session->Find(car), nullptr);
  QTest::keyClick(view, Qt::Key_Z, Qt::ControlModifier);
  ASSERT_NE(session->Find(car), nullptr);
  EXPECT_NEAR(session->Find(car)->lo.x() - x, 1.0, 1e-4);
  EXPECT_EQ(SceneEdits::Load(ProjectLayout(copy).EditedMeshEdits()).edits.size(), 1u);
  // A click on it in the image selects it too, and the image outlines it.
  session->Select(std::nullopt);
  const ui::SceneModel& model = workspace().model();
  const PinholeCamera& frame_camera = model.dataset()->rig().left;
  const Pose cam = LeftCamFromWorld(*model.dataset(), model.trajectory()[1]);
  const MeshInstance* moved = session->Find(car);
  const Vec2 seen = frame_camera.Project(cam * ((moved->lo + moved->hi) / 2));
  auto* image = Find<ui::ImageView>([](ui::ImageView*) { return true; });
  ASSERT_NE(image, nullptr);
  const QSize shown =
      QSize(frame_camera.width, frame_camera.height).scaled(image->size(), Qt::KeepAspectRatio);
  const double scale = static_cast<double>(shown.width()) / frame_camera.width;
  const QPoint in_image(
      (image->width() - shown.width()) / 2 + static_cast<int>(seen.x() * scale),
      (image->height() - shown.height()) / 2 + static_cast<int>(seen.y() * scale));
  QTest::mouseClick(image, Qt::LeftButton, {}, in_image);
  EXPECT_EQ(session->selected(), car);
  EXPECT_FALSE(session->SelectionOutline(1).empty());
  Screenshot(*window_, "scene_edit_moved");
  // Re-render: a background job, then the frame before and after.
  QSignalSpy rendered(&workspace(), &ui::Workspace::SceneReRendered);
  Action("Re-render the ground truth")->trigger();
  ASSERT_TRUE(rendered.wait(120000));
  auto* dialog = window_->findChild<QDialog*>("before_after");
  ASSERT_NE(dialog, nullptr);
  ASSERT_TRUE(QTest::qWaitForWindowExposed(dialog));
  Screenshot(*dialog, "scene_edit_before_after");
  // The edited dataset opens in the window, the moved car where the edit put it.
  auto* open = dialog->findChild<QPushButton*>("open_edited");
  ASSERT_NE(open, nullptr);
  open->click();
  ASSERT_TRUE(QTest::qWaitFor([&] { return !window_->Loading(); }, 30000));
  EXPECT_EQ(workspace().scene_edit(), nullptr);  // another source: the editing ended
  EXPECT_EQ(workspace().model().source(), ProjectLayout(copy).EditedDataset());
}

// Help: F1 shows the keys (taken from the menus) and the mouse.
TEST_F(ViewerGuiTest, F1ShowsTheShortcutSheet) {
  SEMAP_REQUIRE_DISPLAY();
  Open(project());
  QTest::keyClick(window_.get(), Qt::Key_F1);
  auto* sheet = window_->findChild<QMessageBox*>("shortcut_sheet");
  ASSERT_NE(sheet, nullptr);
  EXPECT_TRUE(sheet->isVisible());
  const QString text = sheet->text();
  for (const char* key : {"Ctrl+O", "Ctrl+R", "Space", "Esc", "left drag"}) {
    EXPECT_TRUE(text.contains(key)) << key;
  }
  Screenshot(*sheet, "viewer_help");
  sheet->close();
}

// File > Save camera writes what `semap render --camera` reads; Save 3D view as image a PNG of
// the view's size.
TEST_F(ViewerGuiTest, SavesTheCameraAndTheViewImage) {
  SEMAP_REQUIRE_DISPLAY();
  Open(project());
  const fs::path camera_file = dir_ / "camera.json", image_file = dir_ / "view.png";
  ASSERT_TRUE(window_->SaveCamera(QString::fromStdString(camera_file.string())));
  const ui::ViewCamera saved = ui::ReadViewCamera(camera_file);
  const ui::ViewCamera shown = window_->camera();
  EXPECT_LT((saved.position - shown.position).norm(), 1e-6);
  ASSERT_TRUE(window_->SaveViewImage(QString::fromStdString(image_file.string())));
  const cv::Mat image = ReadImage(image_file);
  QWidget* view = window_->view3d();
  EXPECT_EQ(image.cols, static_cast<int>(view->width() * view->devicePixelRatioF()));
  Semap("render " + project().string() + " --camera " + camera_file.string() + " --out " +
        (dir_ / "render.png").string());
  EXPECT_TRUE(fs::exists(dir_ / "render.png"));
}

// Layout: at the smallest size the window allows, the 3D view is more than a strip and the
// image controls are all on screen (today: a 40-pixel 3D view and no opacity slider at
// 699x433).
TEST_F(ViewerGuiTest, TheSmallestWindowIsStillUsable) {
  SEMAP_REQUIRE_DISPLAY();
  Open(project());
  window_->resize(window_->minimumSizeHint());
  QApplication::processEvents();
  QTest::qWait(50);
  EXPECT_GE(window_->view3d()->height(), 180);
  EXPECT_GE(window_->view3d()->width(), 240);
  auto* opacity = Find<QSlider>([](QSlider* s) { return s->toolTip() == "overlay opacity"; });
  ASSERT_NE(opacity, nullptr);
  EXPECT_TRUE(opacity->isVisible());
  EXPECT_GE(opacity->width(), 60);
  // The log dock collapses from the View menu and comes back.
  QAction* log = Action("Log");
  ASSERT_NE(log, nullptr);
  log->trigger();
  EXPECT_FALSE(window_->findChild<QDockWidget*>("log")->isVisible());
  log->trigger();
  EXPECT_TRUE(window_->findChild<QDockWidget*>("log")->isVisible());
}

// The overhead view: the wheel zooms about the cursor, a drag pans, a click marks the cell,
// a double-click fits again; the scale bar is a round number of metres.
TEST_F(ViewerGuiTest, TheOverheadViewZoomsPansAndMarksThePick) {
  SEMAP_REQUIRE_DISPLAY();
  Open(project());
  window_->ShowTab("overhead");
  auto* map = window_->findChild<ui::MapView*>();
  ASSERT_NE(map, nullptr);
  QApplication::processEvents();
  const QPointF cursor(map->width() * 0.3, map->height() * 0.6);
  const Eigen::Vector2d under = map->ToWorld(cursor);
  const double fit = map->Scale();
  QWheelEvent wheel(cursor, QPointF(map->mapToGlobal(cursor.toPoint())), {}, {0, 240}, Qt::NoButton,
                    Qt::NoModifier, Qt::NoScrollPhase, false);
  QApplication::sendEvent(map, &wheel);
  EXPECT_NEAR(map->Scale(), fit * 1.5625, 1e-9 * fit);                          // two steps of 1.25
  EXPECT_LT((map->ToWorld(cursor) - under).norm(), 1e-9 * (1 + under.norm()));  // about the cursor
  // A 50-pixel drag moves the ground 50 pixels with it.
  const QPoint from(map->width() / 2, map->height() / 2);
  const Eigen::Vector2d before = map->ToWorld(from);
  QTest::mousePress(map, Qt::LeftButton, {}, from);
  QMouseEvent move(QEvent::MouseMove, from + QPoint(50, 0), Qt::NoButton, Qt::LeftButton,
                   Qt::NoModifier);
  QApplication::sendEvent(map, &move);
  QTest::mouseRelease(map, Qt::LeftButton, {}, from + QPoint(50, 0));
  EXPECT_NEAR((map->ToWorld(from + QPoint(50, 0)) - before).norm(), 0, 1e-6);
  EXPECT_FALSE(map->picked());  // a drag is not a click
  QTest::mouseClick(map, Qt::LeftButton, {}, from);
  ASSERT_TRUE(map->picked());
  EXPECT_LT((*map->picked() - map->ToWorld(from)).norm(), 1e-9 * (1 + map->picked()->norm()));
  Screenshot(*window_, "viewer_overhead");
  QTest::mouseDClick(map, Qt::LeftButton, {}, from);
  EXPECT_NEAR(map->Scale(), fit, 1e-9 * fit);
  EXPECT_EQ(ui::MapView::ScaleBarMetres(1.0), 100);
  EXPECT_EQ(ui::MapView::ScaleBarMetres(3.0), 20);  // 33 m in 100 px: 20 m
  EXPECT_EQ(ui::MapView::ScaleBarMetres(0.013), 5000);
}

// View > Camera follows > the vehicle: stepping frames moves the 3D camera behind the vehicle.
TEST_F(ViewerGuiTest, TheCameraFollowsTheVehicleWhileSteppingFrames) {
  SEMAP_REQUIRE_DISPLAY();
  Open(project());
  Action("The vehicle (chase)")->trigger();
  QTest::keyClick(window_->view3d(), Qt::Key_Right);
  ASSERT_EQ(workspace().current_frame(), 1);
  const ui::ViewCamera chase = ui::ChaseCamera(workspace().model().trajectory()[1]);
  EXPECT_LT((window_->camera().position - chase.position).norm(), 1e-6);
  EXPECT_LT((window_->camera().focal_point - chase.focal_point).norm(), 1e-6);
  Action("Nothing (free camera)")->trigger();
  const ui::ViewCamera kept = window_->camera();
  QTest::keyClick(window_->view3d(), Qt::Key_Right);
  EXPECT_LT((window_->camera().position - kept.position).norm(), 1e-9);  // left alone
}

// Camera bookmarks: Ctrl+B keeps the view, Ctrl+1 brings it back after the camera moved, and
// the bookmark is there again when the project is reopened.
TEST_F(ViewerGuiTest, ABookmarkBringsTheViewBack) {
  SEMAP_REQUIRE_DISPLAY();
  Open(project());
  const ui::ViewCamera kept = window_->camera();
  QTest::keyClick(window_->view3d(), Qt::Key_B, Qt::ControlModifier);
  Action("The vehicle (chase)")->trigger();
  QTest::keyClick(window_->view3d(), Qt::Key_Right);  // the camera moves away
  ASSERT_GT((window_->camera().position - kept.position).norm(), 1.0);
  QTest::keyClick(window_->view3d(), Qt::Key_1, Qt::ControlModifier);
  EXPECT_LT((window_->camera().position - kept.position).norm(), 1e-6);
  EXPECT_EQ(workspace().view().follow, ui::CameraFollow::kFree);  // no longer chasing
  Open(project());
  EXPECT_NE(Action("Bookmark 1 (at " + QString::number(kept.position.x(), 'f', 1) + ", " +
                   QString::number(kept.position.y(), 'f', 1) + ", " +
                   QString::number(kept.position.z(), 'f', 1) + ")"),
            nullptr);
}

// With nothing labelled (a dataset without ground truth) the legend says how to get labels
// instead of listing classes that colour nothing; a labelled project lists them.
TEST_F(ViewerGuiTest, TheClassListWaitsForLabels) {
  SEMAP_REQUIRE_DISPLAY();
  const fs::path street = UnlabelledStreet();
  fs::remove_all(street / "world");  // the labelled world mesh
  Open(street);
  auto* legend = window_->findChild<ui::Legend*>();
  ASSERT_NE(legend, nullptr);
  ASSERT_EQ(legend->count(), 1);
  EXPECT_TRUE(legend->item(0)->text().startsWith("Nothing is labelled"))
      << legend->item(0)->text().toStdString();
  Open(project());
  EXPECT_GT(legend->count(), 10);
}

// Fly and first-person navigation: W/A/S/D/E/Q move the camera (eye and focal point together,
// a FlyStep at a time), and with "Drag looks around" a drag turns the view about the eye.
TEST_F(ViewerGuiTest, FlyKeysMoveTheCameraAndADragCanLookAround) {
  SEMAP_REQUIRE_DISPLAY();
  Open(project());
  QWidget* view = window_->view3d();
  view->setFocus();
  const ui::ViewCamera start = window_->camera();
  const Vec3 forward = (start.focal_point - start.position).normalized();
  QTest::keyClick(view, Qt::Key_W);
  const ui::ViewCamera ahead = window_->camera();
  EXPECT_NEAR((ahead.position - start.position).dot(forward), ui::FlyStep(start), 1e-6);
  EXPECT_LT((ahead.focal_point - ahead.position - (start.focal_point - start.position)).norm(),
            1e-6);
  QTest::keyClick(view, Qt::Key_E, Qt::ShiftModifier);  // five steps up
  EXPECT_NEAR((window_->camera().position - ahead.position).dot(ui::WorldUp()),
              5 * ui::FlyStep(ahead), 1e-6);
  // D is also "frame done" while labelling: here it flies right.
  const ui::ViewCamera up = window_->camera();
  QTest::keyClick(view, Qt::Key_D);
  EXPECT_NEAR((window_->camera().position - up.position).norm(), ui::FlyStep(up), 1e-6);
  EXPECT_NEAR((window_->camera().position - up.position).dot(ui::WorldUp()), 0, 1e-6);
  // Looking around: the eye stays, the focal point swings.
  QTest::keyClick(view, Qt::Key_L);
  ASSERT_TRUE(workspace().view().drag_looks_around);
  const ui::ViewCamera before = window_->camera();
  const QPoint centre(view->width() / 2, view->height() / 2);
  QTest::mousePress(view, Qt::LeftButton, {}, centre);
  for (int i = 1; i <= 10; ++i) {
    QMouseEvent move(QEvent::MouseMove, centre + QPoint(10 * i, 0), Qt::NoButton, Qt::LeftButton,
                     Qt::NoModifier);
    QApplication::sendEvent(view, &move);
  }
  QTest::mouseRelease(view, Qt::LeftButton, {}, centre + QPoint(100, 0));
  const ui::ViewCamera looked = window_->camera();
  EXPECT_LT((looked.position - before.position).norm(), 1e-6);
  EXPECT_GT((looked.focal_point - before.focal_point).norm(), 1.0);
}

// On a real KITTI sequence the current frame's velodyne scan is a layer (6 toggles it), it
// moves with the frames, and a dataset without scans has the layer greyed out.
TEST_F(ViewerGuiTest, TheKittiScanIsALayerThatFollowsTheFrames) {
  SEMAP_REQUIRE_DISPLAY();
  SEMAP_REQUIRE_SHARED_DATA("kitti-mini/velodyne/000000.bin");
  Open(testing::SharedDataDir() / "kitti-mini");
  QAction* points = Action("LiDAR points");
  ASSERT_NE(points, nullptr);
  EXPECT_TRUE(points->isEnabled());
  EXPECT_TRUE(points->isChecked());
  const size_t first = workspace().scan().points.size();
  EXPECT_GT(first, 100000u);
  Screenshot(*window_, "viewer_kitti_points");
  QTest::keyClick(window_->view3d(), Qt::Key_Right);
  ASSERT_EQ(workspace().current_frame(), 1);
  EXPECT_NE(workspace().scan().points.size(), first);  // the next sweep
  QTest::keyClick(window_->view3d(), Qt::Key_6);
  EXPECT_FALSE(workspace().view().visible(ui::SceneLayer::kPoints));
  EXPECT_TRUE(workspace().scan().points.empty());
  Open(project());
  EXPECT_FALSE(points->isEnabled());
}

// Help: every control of the window (and of the labelling panel) says what it does when the
// pointer rests on it.
TEST_F(ViewerGuiTest, EveryControlHasATooltip) {
  SEMAP_REQUIRE_DISPLAY();
  Open(project());
  int controls = 0;
  for (QWidget* w : window_->findChildren<QWidget*>()) {
    const bool control = qobject_cast<QComboBox*>(w) || qobject_cast<QCheckBox*>(w) ||
                         qobject_cast<QAbstractSpinBox*>(w) || qobject_cast<QPushButton*>(w) ||
                         (qobject_cast<QAbstractSlider*>(w) && !qobject_cast<QScrollBar*>(w));
    if (!control) continue;
    ++controls;
    EXPECT_FALSE(w->toolTip().isEmpty())
        << w->metaObject()->className() << " \"" << w->objectName().toStdString() << "\" "
        << (qobject_cast<QCheckBox*>(w) ? qobject_cast<QCheckBox*>(w)->text().toStdString() : "")
        << (qobject_cast<QComboBox*>(w) ? qobject_cast<QComboBox*>(w)->currentText().toStdString()
                                        : "");
  }
  EXPECT_GT(controls, 15);
}

// Issue 26: on a synthetic street the overhead view can show the world's labels from above on
// the map's grid (T), to compare with the map; the view draws something else then.
TEST_F(ViewerGuiTest, TheOverheadViewShowsTheTruthFromAbove) {
  SEMAP_REQUIRE_DISPLAY();
  Open(project());
  QAction* truth = Action("Overhead: the world's truth from above");
  ASSERT_NE(truth, nullptr);
  ASSERT_TRUE(truth->isEnabled()) << truth->toolTip().toStdString();
  window_->ShowTab("overhead");
  auto* map = window_->findChild<ui::MapView*>();
  ASSERT_NE(map, nullptr);
  QApplication::processEvents();
  const QImage drawn = map->grab().toImage();
  QTest::keyClick(window_.get(), Qt::Key_T);
  ASSERT_TRUE(workspace().view().overhead_truth);
  EXPECT_TRUE(map->showing_truth());
  QApplication::processEvents();
  EXPECT_NE(map->grab().toImage(), drawn);
  Screenshot(*window_, "viewer_overhead_truth");
  QTest::keyClick(window_.get(), Qt::Key_T);
  EXPECT_FALSE(map->showing_truth());
}

}  // namespace
}  // namespace semap
