#pragma once
// The viewer's Charts dock: the project report's charts (ui/workspace/report.h, the stages' own
// figures, read without the pictures) one at a time, drawn by ui/chart_renderer.h; the charts
// that follow frames (the trajectory, the export per frame) mark the workspace's frame. The
// widget forwards the choice and draws; the charts and the marker are the report's.

#include <QWidget>
#include <vector>

#include "ui/workspace/report.h"
#include "ui/workspace/workspace.h"

class QComboBox;
class QLabel;
class QTimer;

namespace semap::ui {

class ChartsPanel : public QWidget {
  Q_OBJECT

 public:
  explicit ChartsPanel(Workspace& workspace, QWidget* parent = nullptr);

  /// The chooser of the chart shown (one entry per chart of the report).
  QComboBox* chooser() const { return chooser_; }
  /// The chart as last drawn (with the frame's marker), empty when there is none.
  const report::Chart* shown() const { return shown_.id.empty() ? nullptr : &shown_; }
  /// What was drawn, at the panel's size.
  const QImage& picture() const { return picture_; }

 protected:
  void resizeEvent(QResizeEvent* event) override;
  void showEvent(QShowEvent* event) override;

 private:
  /// Reads the open project's charts (on Opened); a dataset without a project has none.
  void Reload();
  /// Draws the chosen chart at the current frame, when the panel is visible.
  void Redraw();
  /// Redraw once the events in flight are handled (a splitter drag, a playing timeline).
  void ScheduleRedraw();

  Workspace& workspace_;
  std::vector<report::Chart> charts_;
  report::Chart shown_;
  QImage picture_;
  QComboBox* chooser_;
  QLabel* canvas_;
  QTimer* redraw_timer_;
  bool stale_ = true;  ///< the project changed while the panel was hidden
};

}  // namespace semap::ui
