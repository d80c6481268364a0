#include "ui/workspace/label_tools.h"

#include <Qt>
#include <algorithm>
#include <atomic>
#include <cmath>

#include "ui/workspace/annotation_session.h"
#include "ui/workspace/workspace.h"

namespace semap::ui {

namespace {

bool Inside(const cv::Mat& image, const cv::Point2d& p) {
  return p.x >= -0.5 && p.y >= -0.5 && p.x < image.cols - 0.5 && p.y < image.rows - 0.5;
}

}  // namespace

void LabelToolSettings::Grow(int steps) {
  radius = std::clamp(radius * std::pow(1.25, steps), kMinRadius, kMaxRadius);
}

AnnotationSession* LabelTool::session() const { return workspace_.annotation(); }

const LabelToolSettings& LabelTool::settings() const { return workspace_.label_tools(); }

LabelOp LabelTool::MakeOp(LabelOp::Kind kind) const {
  LabelOp op;
  op.kind = kind;
  op.radius = settings().radius;
  op.protection = settings().protection;
  op.source = settings().take_source;
  op.scale = settings().scale;
  if (session() != nullptr) {
    op.label = session()->label();
    op.instance = session()->instance();
  }
  return op;
}

std::uint64_t LabelTool::NextStroke() {
  static std::atomic<std::uint64_t> next{1};
  return next++;
}

std::string BrushTool::name() const {
  switch (mode_) {
    case Mode::kPaint:
      return "brush";
    case Mode::kErase:
      return "eraser";
    case Mode::kTake:
      return "take (brush)";
  }
  return "brush";
}

bool BrushTool::OnImage(const ImageInput& input) {
  cursor_ = input.pixel;
  AnnotationSession* s = session();
  if (s == nullptr) return false;
  const LabelOp::Kind kind = mode_ == Mode::kPaint   ? LabelOp::Kind::kBrush
                             : mode_ == Mode::kErase ? LabelOp::Kind::kErase
                                                     : LabelOp::Kind::kTake;
  switch (input.type) {
    case ImageInput::Type::kPress: {
      if (!input.left || !Inside(s->image(), input.pixel)) return false;
      stroke_ = MakeOp(kind);
      stroke_.points = {input.pixel};
      stroke_id_ = NextStroke();
      s->ApplyPart(stroke_, stroke_id_);  // the first dab shows at once
      return true;
    }
    case ImageInput::Type::kMove: {
      if (stroke_id_ == 0) return true;  // the cursor moved: only the preview changes
      LabelOp segment = stroke_;
      segment.points = {stroke_.points.back(), input.pixel};
      stroke_.points.push_back(input.pixel);
      s->ApplyPart(segment, stroke_id_);
      return true;
    }
    case ImageInput::Type::kRelease:
      if (stroke_id_ == 0) return false;
      s->FinishStroke(stroke_);
      stroke_id_ = 0;
      return true;
    case ImageInput::Type::kDoubleClick:
      return false;
  }
  return false;
}

bool BrushTool::OnKey(int key, bool /*shift*/) {
  if (key == Qt::Key_BracketRight || key == Qt::Key_BracketLeft) {
    workspace_.label_tools().Grow(key == Qt::Key_BracketRight ? 1 : -1);
    return true;
  }
  return false;
}

ToolPreview BrushTool::Preview() const {
  ToolPreview preview;
  preview.cursor = cursor_;
  preview.radius = settings().radius;
  return preview;
}

bool PolygonTool::OnImage(const ImageInput& input) {
  cursor_ = input.pixel;
  AnnotationSession* s = session();
  if (s == nullptr) return false;
  if (input.type == ImageInput::Type::kDoubleClick) {
    // The press of the double-click already placed the vertex.
    Close();
    return true;
  }
  if (input.type != ImageInput::Type::kPress || !input.left) {
    return input.type == ImageInput::Type::kMove;
  }
  if (!Inside(s->image(), input.pixel)) return false;
  vertices_.push_back(input.pixel);
  return true;
}

void PolygonTool::Close() {
  if (vertices_.size() >= 3 && session() != nullptr) {
    LabelOp op = MakeOp(take_ ? LabelOp::Kind::kTake : LabelOp::Kind::kPolygon);
    op.polygon = take_;
    op.points = vertices_;
    session()->Apply(op);
  }
  vertices_.clear();
}

bool PolygonTool::OnKey(int key, bool /*shift*/) {
  switch (key) {
    case Qt::Key_Return:
    case Qt::Key_Enter:
      Close();
      return true;
    case Qt::Key_Backspace:
      if (vertices_.empty()) return false;
      vertices_.pop_back();
      return true;
    case Qt::Key_Escape:
      if (vertices_.empty()) return false;
      vertices_.clear();
      return true;
    default:
      return false;
  }
}

ToolPreview PolygonTool::Preview() const {
  ToolPreview preview;
  preview.path = vertices_;
  if (cursor_ && !vertices_.empty()) preview.path.push_back(*cursor_);
  preview.cursor = cursor_;
  return preview;
}

bool SuperpixelTool::OnImage(const ImageInput& input) {
  AnnotationSession* s = session();
  if (s == nullptr) return false;
  switch (input.type) {
    case ImageInput::Type::kPress: {
      if (!input.left || !Inside(s->image(), input.pixel)) return false;
      stroke_ = MakeOp(LabelOp::Kind::kSuperpixel);
      stroke_.points = {input.pixel};
      stroke_id_ = NextStroke();
      s->ApplyPart(stroke_, stroke_id_);
      return true;
    }
    case ImageInput::Type::kMove: {
      if (stroke_id_ == 0 || !Inside(s->image(), input.pixel)) return true;
      LabelOp part = stroke_;
      part.points = {input.pixel};
      stroke_.points.push_back(input.pixel);
      s->ApplyPart(part, stroke_id_);
      return true;
    }
    case ImageInput::Type::kRelease:
      if (stroke_id_ == 0) return false;
      s->FinishStroke(stroke_);
      stroke_id_ = 0;
      return true;
    case ImageInput::Type::kDoubleClick:
      return false;
  }
  return false;
}

bool FloodTool::OnImage(const ImageInput& input) {
  AnnotationSession* s = session();
  if (s == nullptr || input.type != ImageInput::Type::kPress || !input.left ||
      !Inside(s->image(), input.pixel)) {
    return false;
  }
  LabelOp op = MakeOp(LabelOp::Kind::kFlood);
  op.protection = {};  // the region is one label already
  op.points = {input.pixel};
  s->Apply(op);
  return true;
}

bool EyedropperTool::OnImage(const ImageInput& input) {
  AnnotationSession* s = session();
  if (s == nullptr || input.type != ImageInput::Type::kPress || !Inside(s->image(), input.pixel)) {
    return false;
  }
  const cv::Point p(static_cast<int>(std::lround(input.pixel.x)),
                    static_cast<int>(std::lround(input.pixel.y)));
  s->SetLabel(s->annotation().labels.at<std::uint8_t>(p));
  return true;
}

}  // namespace semap::ui
