#pragma once
// The labelling dock: the tools, the palette (hotkeys 1-9 and 0, a search box), the tools'
// settings, the view's overlays, the frame's status and undo depth; and the status strip that
// shows every frame's status under the timeline. Both only forward to and show the workspace's
// annotation session (ui/workspace/annotation_session.h).

#include <QWidget>

#include "ui/label_view.h"
#include "ui/workspace/workspace.h"

class QActionGroup;
class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QListWidget;
class QSlider;
class QToolBar;

namespace semap::ui {

class LabelPanel : public QWidget {
  Q_OBJECT

 public:
  LabelPanel(Workspace& workspace, LabelView& view, QWidget* parent = nullptr);
  /// The tools as checkable actions with their keys (B, E, P, S, F, I, T, Shift+T).
  QActionGroup* tools() const { return tools_; }
  /// Selects the tool named `name` ("brush", "polygon", ...).
  void SelectTool(const QString& name);

 private:
  void Rebuild();  ///< after a session starts: the palette of its label set
  void Refresh();  ///< the session's state into the controls
  void SetTool(const QString& name);

  Workspace& workspace_;
  LabelView& view_;
  QActionGroup* tools_ = nullptr;
  QToolBar* toolbar_ = nullptr;
  QLineEdit* search_ = nullptr;
  QListWidget* palette_ = nullptr;
  QDoubleSpinBox* radius_ = nullptr;
  QComboBox* protect_ = nullptr;
  QComboBox* scale_ = nullptr;
  QComboBox* source_ = nullptr;
  QSlider* opacity_ = nullptr;
  QCheckBox* outline_ = nullptr;
  QCheckBox* instances_ = nullptr;
  QCheckBox* disagreement_ = nullptr;
  QLabel* state_ = nullptr;
};

/// Every frame's status as a coloured strip (grey empty, orange in progress, green done), the
/// current frame marked; a click moves there.
class StatusStrip : public QWidget {
  Q_OBJECT

 public:
  explicit StatusStrip(Workspace& workspace, QWidget* parent = nullptr);

 protected:
  void paintEvent(QPaintEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;

 private:
  Workspace& workspace_;
};

}  // namespace semap::ui
