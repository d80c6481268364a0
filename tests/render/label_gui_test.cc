// The labelling GUI driven as a person does: QTest mouse and key events on the real main window
// under Xvfb (they skip without an X server). Paint a stroke, draw a polygon, click a
// superpixel, undo, switch frames (which saves), autosave; and a baseline of the overlay.

#include <gtest/gtest.h>

#include <QApplication>
#include <QMouseEvent>
#include <QSignalSpy>
#include <QTest>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "gui_testing.h"
#include "image_compare.h"
#include "io/image_io.h"
#include "testing.h"
#include "ui/label_panel.h"
#include "ui/label_view.h"
#include "ui/main_window.h"

namespace semap::render_testing {
namespace {

namespace fs = std::filesystem;
using ui::AnnotationSession;

// Two 160x100 images of a street (sky, building, road, a car) with ground truth in camvid11.
class LabelGuiTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::getenv("DISPLAY") == nullptr) return;
    TestApp();
    for (int i = 0; i < 2; ++i) {
      cv::Mat image(100, 160, CV_8UC3), gt(100, 160, CV_8UC1);
      image.rowRange(0, 30).setTo(cv::Scalar(210, 190, 170));
      gt.rowRange(0, 30).setTo(0);
      image.rowRange(30, 60).setTo(cv::Scalar(50, 50, 150));
      gt.rowRange(30, 60).setTo(1);
      image.rowRange(60, 100).setTo(cv::Scalar(95, 95, 95));
      gt.rowRange(60, 100).setTo(3);
      image(cv::Rect(40 + 20 * i, 55, 40, 25)).setTo(cv::Scalar(170, 25, 25));
      gt(cv::Rect(40 + 20 * i, 55, 40, 25)).setTo(8);
      WriteImage(dir_ / "images" / ("frame" + std::to_string(i) + ".png"), image);
      WriteImage(dir_ / "gt" / ("frame" + std::to_string(i) + ".png"), gt);
    }
    window_ = std::make_unique<ui::MainWindow>();
    window_->resize(1400, 900);
    window_->show();
    ASSERT_TRUE(window_->OpenPath(QString::fromStdString((dir_ / "images").string())));
    ui::AnnotationSetup setup = ui::MakeAnnotationSetup(dir_ / "images", "camvid11", "empty",
                                                        dir_ / "project", dir_ / "gt");
    setup.autosave_ms = 300;
    ASSERT_TRUE(window_->StartLabelling(std::move(setup)));
    ASSERT_TRUE(QTest::qWaitForWindowExposed(window_.get()));
    // Xvfb has no window manager to activate the window, and shortcuts need an active one.
    QApplication::setActiveWindow(window_.get());
    ASSERT_EQ(QApplication::activeWindow(), window_.get());
    QApplication::processEvents();
    view_ = window_->label_view();
    view_->setFocus();
  }

  AnnotationSession& session() { return *window_->workspace().annotation(); }
  // With SEMAP_SCREENSHOT_DIR set, the window as it is now goes to <dir>/<name>.png (the
  // screenshots of docs/annotation.md).
  void Screenshot(const std::string& name) {
    if (const char* dir = std::getenv("SEMAP_SCREENSHOT_DIR")) {
      QApplication::processEvents();
      window_->SaveScreenshot(QString::fromStdString((fs::path(dir) / (name + ".png")).string()));
    }
  }
  QPoint At(double x, double y) const { return view_->ToScreen({x, y}).toPoint(); }
  int LabelAt(int x, int y) { return session().annotation().labels.at<uint8_t>(y, x); }
  void Key(Qt::Key key, Qt::KeyboardModifiers modifiers = Qt::NoModifier) {
    QTest::keyClick(view_, key, modifiers);  // as typed with the image view focused
    QApplication::processEvents();
  }

  semap::testing::ScratchDir dir_;
  std::unique_ptr<ui::MainWindow> window_;
  ui::LabelView* view_ = nullptr;
};

TEST_F(LabelGuiTest, PaintAPolygonASuperpixelThenUndo) {
  SEMAP_REQUIRE_DISPLAY();
  ASSERT_EQ(session().index(), 0);
  EXPECT_EQ(LabelAt(20, 80), 11);  // starts empty: void
  // Brush: class 4 (road, key "4"), a stroke along the road.
  Key(Qt::Key_B);
  Key(Qt::Key_4);
  EXPECT_EQ(session().label(), 3);
  QTest::mousePress(view_, Qt::LeftButton, Qt::NoModifier, At(20, 80));
  // The drag as events straight to the view: QTest::mouseMove moves the X pointer, whose
  // motion events arrive late (or merged) on a loaded machine.
  for (int x = 25; x <= 60; x += 5) {
    QMouseEvent move(QEvent::MouseMove, At(x, 80), Qt::NoButton, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(view_, &move);
  }
  QTest::mouseRelease(view_, Qt::LeftButton, Qt::NoModifier, At(60, 80));
  EXPECT_EQ(LabelAt(20, 80), 3);
  EXPECT_EQ(LabelAt(40, 82), 3);
  EXPECT_EQ(session().history().undo_count(), 1u);  // one press, one step

  // Polygon: class 2 (building), three clicks and Enter.
  Key(Qt::Key_P);
  Key(Qt::Key_2);
  for (const QPoint p : {At(100, 35), At(150, 35), At(150, 55)}) {
    QTest::mouseClick(view_, Qt::LeftButton, Qt::NoModifier, p);
  }
  Key(Qt::Key_Return);
  EXPECT_EQ(LabelAt(140, 38), 1);
  EXPECT_EQ(LabelAt(105, 50), 11);  // below the diagonal: outside
  EXPECT_EQ(session().history().undo_count(), 2u);

  // Superpixel: class 1 (sky), a click in the sky fills its medium superpixel exactly.
  Key(Qt::Key_S);
  Key(Qt::Key_1);
  QTest::mouseClick(view_, Qt::LeftButton, Qt::NoModifier, At(80, 10));
  const cv::Mat& ids = session().Superpixels(SuperpixelScale::kMedium);
  const int id = ids.at<int>(10, 80);
  EXPECT_EQ(cv::countNonZero((ids == id) & (session().annotation().labels != 0)), 0);
  EXPECT_EQ(session().history().undo_count(), 3u);

  Screenshot("annotation_tools");
  view_->ShowHelp(true);
  Screenshot("annotation_help");
  view_->ShowHelp(false);

  // Ctrl+Z undoes the superpixel, then the polygon.
  Key(Qt::Key_Z, Qt::ControlModifier);
  EXPECT_EQ(LabelAt(80, 10), 11);
  Key(Qt::Key_Z, Qt::ControlModifier);
  EXPECT_EQ(LabelAt(140, 38), 11);
  Key(Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
  EXPECT_EQ(LabelAt(140, 38), 1);
}

TEST_F(LabelGuiTest, SwitchingFramesSavesAndTheTimerSavesToo) {
  SEMAP_REQUIRE_DISPLAY();
  Key(Qt::Key_B);
  Key(Qt::Key_9);  // car
  QTest::mouseClick(view_, Qt::LeftButton, Qt::NoModifier, At(60, 65));
  EXPECT_TRUE(session().dirty());
  const fs::path saved = ProjectLayout(dir_ / "project").AnnotationLabels("frame0");
  Key(Qt::Key_Right);
  EXPECT_EQ(session().index(), 1);
  ASSERT_TRUE(fs::exists(saved));
  EXPECT_EQ(ReadImage(saved).at<uint8_t>(65, 60), 8);
  // On frame 1, an edit is saved by the timer (300 ms here, 30 s by default).
  QSignalSpy spy(&session(), &AnnotationSession::Saved);
  QTest::mouseClick(view_, Qt::LeftButton, Qt::NoModifier, At(30, 90));
  ASSERT_TRUE(spy.wait(5000));
  EXPECT_TRUE(fs::exists(ProjectLayout(dir_ / "project").AnnotationLabels("frame1")));
  EXPECT_FALSE(session().dirty());
}

// The overlay as drawn: classes at the default opacity over the image, class boundaries in
// white, for the ground truth of frame 0 (taken with the take-from polygon over the whole
// image). A baseline so that a change to the colours, blending or outlines is seen.
TEST_F(LabelGuiTest, OverlayBaseline) {
  SEMAP_REQUIRE_DISPLAY();
  window_->label_panel()->SelectTool("take (polygon)");
  window_->workspace().label_tools().take_source = "gt";
  for (const QPoint p : {At(-0.5, -0.5), At(159.4, -0.5), At(159.4, 99.4), At(-0.5, 99.4)}) {
    QTest::mouseClick(view_, Qt::LeftButton, Qt::NoModifier, p);
  }
  Key(Qt::Key_Return);
  EXPECT_EQ(cv::countNonZero(session().annotation().labels != *session().Source("gt")), 0);
  const QImage composed = view_->composed().convertToFormat(QImage::Format_RGB32);
  cv::Mat bgr;
  cv::cvtColor(cv::Mat(composed.height(), composed.width(), CV_8UC4,
                       const_cast<uchar*>(composed.bits()), composed.bytesPerLine()),
               bgr, cv::COLOR_BGRA2BGR);
  const std::string problem = CheckAgainstBaseline(bgr, "label_overlay");
  EXPECT_TRUE(problem.empty()) << problem;
}

}  // namespace
}  // namespace semap::render_testing
