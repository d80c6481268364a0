// The viewer's bugs found by a new user (issue 23), each reproduced with QTest mouse and key
// events on the real main window under Xvfb (the tests skip without an X server). The scene is
// a small synthetic street made with `semap synth` and `semap run`.

#include "viewer_gui_fixture.h"

namespace semap {
namespace {

namespace fs = std::filesystem;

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

// An area (the street and the drive back along it) opens like a drive, and the overhead view
// draws its trajectory one line per drive: none from one drive's last frame to the next one's
// first.
TEST_F(ViewerGuiTest, TheOverheadViewDrawsAnAreasDrivesApart) {
  SEMAP_REQUIRE_DISPLAY();
  Semap("synth --frames 5 --reverse --out " + (dir_ / "back").string());
  testing::WriteFile(dir_ / "area.json",
                     R"({"format": "semap-area", "version": 1, "drives": [{"dataset": ")" +
                         dataset().string() + R"("}, {"dataset": "back"}]})");
  Open(dir_ / "area.json");
  window_->ShowTab("overhead");
  auto* map = window_->findChild<ui::MapView*>();
  ASSERT_NE(map, nullptr);
  const std::vector<Pose>& poses = workspace().model().trajectory();
  ASSERT_EQ(poses.size(), 10u);
  // The trajectory's orange (255, 140, 26) halfway between two frames' camera centres, with the
  // current frame's yellow marker on the other drive.
  const auto line_between = [&](int a, int b, int current) {
    workspace().SetFrame(current);
    QApplication::processEvents();
    const QColor c = map->grab().toImage().pixelColor(
        map->ToScreen(0.5 * (poses[a].translation() + poses[b].translation())).toPoint());
    return c.red() > 200 && c.green() > 90 && c.green() < 190 && c.blue() < 100;
  };
  EXPECT_TRUE(line_between(2, 3, 7));   // the street
  EXPECT_TRUE(line_between(6, 7, 2));   // the drive back, one lane over
  EXPECT_FALSE(line_between(4, 5, 2));  // the street's end to the drive back's start
  Screenshot(*window_, "viewer_overhead_area");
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

// Issue 25: View > Charts shows the report's charts; the trajectory comes first and marks the
// timeline's frame, and the chooser switches to any other chart of the project.
TEST_F(ViewerGuiTest, TheChartsDockFollowsTheTimeline) {
  SEMAP_REQUIRE_DISPLAY();
  Open(project());
  auto* dock = Find<QDockWidget>([](QDockWidget* d) { return d->objectName() == "charts"; });
  ASSERT_NE(dock, nullptr);
  EXPECT_FALSE(dock->isVisible());
  Action("Charts")->trigger();
  ASSERT_TRUE(QTest::qWaitFor([&] { return dock->isVisible(); }, 2000));
  auto* panel = qobject_cast<ui::ChartsPanel*>(dock->widget());
  ASSERT_NE(panel, nullptr);
  ASSERT_NE(panel->shown(), nullptr);
  EXPECT_EQ(panel->shown()->id, "trajectory");
  EXPECT_GT(panel->chooser()->count(), 5);
  window_->ShowFrame(3);  // redrawn once the events in flight are handled
  ASSERT_TRUE(QTest::qWaitFor(
      [&] {
        const auto& last = panel->shown()->series.back();
        return last.name == "this frame" && last.x.size() == 1 &&
               last.x[0] == panel->shown()->frame_x[3];
      },
      2000));
  const ui::report::Series& marker = panel->shown()->series.back();
  EXPECT_EQ(marker.name, "this frame");
  ASSERT_EQ(marker.x.size(), 1U);
  EXPECT_EQ(marker.x[0], panel->shown()->frame_x[3]);
  EXPECT_FALSE(panel->picture().isNull());
  Screenshot(*window_, "viewer_charts_dock");
  const int times = panel->chooser()->findText("Dataset and run: Time per stage");
  ASSERT_GE(times, 0);
  panel->chooser()->setCurrentIndex(times);
  EXPECT_EQ(panel->shown()->id, "stage_times");
  window_->ShowFrame(4);  // a chart that does not follow frames is not redrawn with a marker
  QTest::qWait(100);
  EXPECT_NE(panel->shown()->series.back().name, "this frame");
}

}  // namespace
}  // namespace semap
