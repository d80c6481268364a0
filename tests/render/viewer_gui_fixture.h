#pragma once
// The viewer's GUI tests' fixture: a small synthetic street made with `semap synth` and `semap
// run` once for the suite, a real main window per test, and helpers to find its widgets and
// actions and to take screenshots (SEMAP_SCREENSHOT_DIR).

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
#include "ui/charts_panel.h"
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

namespace fs = std::filesystem;

inline void Semap(const std::string& arguments) {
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

  inline static testing::ScratchDir* shared_ = nullptr;
  testing::ScratchDir dir_;
  std::unique_ptr<ui::MainWindow> window_;
};

}  // namespace semap
