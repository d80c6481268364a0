#pragma once
// The image view in labelling mode: the frame with the annotation over it (class colours at an
// opacity, or instance colours; optional class boundaries and the pixels that disagree with the
// prediction), zoom down to single pixels (nearest neighbour) and pan, the tool's preview (brush
// circle, polygon) and a keyboard help overlay. Pointer input goes to the workspace's tool at
// frame pixels; edits redraw only the pixels they changed.
//
// Mouse: left = the tool; right or middle drag = pan; wheel = zoom about the cursor; Shift +
// wheel = brush radius. Keys go to the tool first ([ ] radius, Enter, Backspace, Escape).

#include <QImage>
#include <QPoint>
#include <QPointF>
#include <QRect>
#include <QWidget>

#include "ui/workspace/workspace.h"

namespace semap::ui {

struct LabelViewOptions {
  double opacity = 0.55;      ///< of the class colours over the image
  bool outline = true;        ///< class boundaries in white
  bool instances = false;     ///< instance colours instead of class colours
  bool disagreement = false;  ///< magenta where the labels differ from the prediction
};

class LabelView : public QWidget {
  Q_OBJECT

 public:
  explicit LabelView(Workspace& workspace, QWidget* parent = nullptr);

  const LabelViewOptions& options() const { return options_; }
  void SetOptions(const LabelViewOptions& options);
  /// Screen pixels per frame pixel; 1 = one to one.
  double zoom() const { return zoom_; }
  /// Fits the frame into the widget.
  void Fit();
  void ShowHelp(bool on);
  bool help_shown() const { return help_; }
  /// The widget position of the centre of frame pixel (u, v), and back.
  QPointF ToScreen(const cv::Point2d& pixel) const;
  cv::Point2d ToFrame(const QPointF& screen) const;
  /// The composed frame (image and annotation, before zoom) as drawn.
  const QImage& composed() const { return composed_; }

 protected:
  void paintEvent(QPaintEvent* event) override;
  void resizeEvent(QResizeEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void mouseDoubleClickEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;
  void keyPressEvent(QKeyEvent* event) override;

 private:
  void OnFrameOpened();
  /// Recomposes the frame pixels in `rect` (grown by one for the boundaries) and repaints them.
  void Recompose(const QRect& rect);
  void Forward(QMouseEvent* event, ImageInput::Type type);
  QRect ScreenRect(const QRect& frame_rect) const;

  Workspace& workspace_;
  LabelViewOptions options_;
  QImage image_;     ///< the frame, RGB32
  QImage composed_;  ///< the frame with the annotation over it, RGB32
  double zoom_ = 1;
  QPointF origin_;  ///< widget position of the top-left corner of pixel (0, 0)
  bool fitted_ = false;
  bool help_ = false;
  bool panning_ = false;
  QPoint pan_from_;
};

}  // namespace semap::ui
