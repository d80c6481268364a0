// The viewer's 3D editing driven with QTest mouse and key events on the real main window under
// Xvfb (the tests skip without an X server): labelling the mesh and editing the scene.
#include "viewer_gui_fixture.h"

namespace semap {
namespace {

namespace fs = std::filesystem;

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

}  // namespace
}  // namespace semap
