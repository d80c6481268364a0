// The main window's help: Help > Keyboard and mouse (F1), made from the menus' own actions.
#include <QAction>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>

#include "ui/main_window.h"

namespace semap::ui {

QString MainWindow::ShortcutSheet() const {
  // From the actions themselves, so the sheet cannot drift from the keys.
  QString text = "<table>";
  for (QAction* menu : menuBar()->actions()) {
    if (menu->menu() == nullptr) continue;
    for (QAction* a : menu->menu()->actions()) {
      if (a->shortcut().isEmpty()) continue;
      const QString when = menu->menu() == label_menu_ ? " (while labelling)" : "";
      text += QString("<tr><td><b>%1</b></td><td>%2</td></tr>")
                  .arg(a->shortcut().toString(QKeySequence::NativeText).toHtmlEscaped(),
                       a->text().remove('&').toHtmlEscaped() + when);
    }
  }
  const char* mouse[][2] = {
      {"left drag",
       "turn about the vertical and tilt (the road stays level); looking around: "
       "the same about the eye"},
      {"W A S D (3D view)", "fly forward, left, back, right (Shift: five times as far)"},
      {"E Q (3D view)", "fly up, down"},
      {"middle drag, Shift + left drag", "pan"},
      {"wheel, right drag", "zoom"},
      {"click",
       "what is under it (class, confidence, coordinates); in 3D also a marker, and "
       "the distance from the previous one"},
      {"Esc (3D view)", "remove the markers"},
      {"labelling the 3D model: left drag, click",
       "the 3D tool (brush, lasso, fill, grow on plane, box, eyedropper)"},
      {"labelling the 3D model: Ctrl + left drag", "turn the view"},
      {"editing the scene: click (3D or image)", "select a vehicle"},
      {"editing the scene: left drag on the selection", "move it on the ground"},
      {"editing the scene: arrows, R, Delete",
       "move 0.1 m (Shift: 1 m), turn 5 degrees (Shift+R: the other way), remove"},
      {"double-click a camera", "go to its frame"},
      {"overhead view: click", "the cell, or the frame of the trajectory near it"}};
  for (const auto& [input, what] : mouse) {
    text += QString("<tr><td><b>%1</b></td><td>%2</td></tr>").arg(input, what);
  }
  return text + "</table>";
}

void MainWindow::ShowShortcutSheet() {
  auto* box = new QMessageBox(QMessageBox::NoIcon, "Keyboard and mouse", ShortcutSheet(),
                              QMessageBox::Close, this);
  box->setObjectName("shortcut_sheet");
  box->setTextFormat(Qt::RichText);
  box->setAttribute(Qt::WA_DeleteOnClose);
  box->setModal(false);
  box->show();
}

}  // namespace semap::ui
