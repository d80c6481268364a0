#include "ui/workspace/mesh_tools.h"

#include <Qt>
#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "semantic3d/face_buffer.h"
#include "ui/workspace/workspace.h"

namespace semap::ui {

const char* MeshToolModeName(MeshToolSettings::Mode mode) {
  switch (mode) {
    case MeshToolSettings::Mode::kBrush:
      return "brush";
    case MeshToolSettings::Mode::kLasso:
      return "lasso";
    case MeshToolSettings::Mode::kFill:
      return "fill";
    case MeshToolSettings::Mode::kPlane:
      return "grow plane";
    case MeshToolSettings::Mode::kEyedropper:
      return "eyedropper";
  }
  return "";
}

bool MeshLabelTool::MakeView(const SceneInput& input) {
  try {
    auto [camera, world_from_cam] = PinholeOfView(input.camera, input.width, input.height);
    MeshView view;
    view.camera = camera;
    view.cam_from_world = world_from_cam.inverse();
    FaceBufferOptions options;
    options.max_depth_m = 1e4;  // everything the view shows
    // What the view draws: the session's faces but the hidden classes'.
    const MeshLayer& layer = *workspace_.mesh();
    FaceBuffer buffer = RenderFaceBuffer(*layer.mesh, view.camera, view.cam_from_world, options);
    if (const MeshLayer::FaceMap* map = layer.face_map.get()) {
      for (int v = 0; v < buffer.face.rows; ++v) {
        int* row = buffer.face.ptr<int>(v);
        for (int u = 0; u < buffer.face.cols; ++u) {
          if (row[u] >= 0) row[u] = map->source_faces[row[u]];
        }
      }
      view.hidden.resize(map->drawn_face.size());
      for (size_t f = 0; f < map->drawn_face.size(); ++f) view.hidden[f] = map->drawn_face[f] < 0;
    }
    view.face_ids = std::move(buffer.face);
    view.depth = std::move(buffer.depth);
    view_ = std::move(view);
    return true;
  } catch (const Error& e) {
    workspace_.Report(std::string("3D labelling needs a perspective view: ") + e.what());
    return false;
  }
}

int MeshLabelTool::FaceAt(cv::Point2d pixel) const { return view_ ? FaceNear(*view_, pixel) : -1; }

bool MeshLabelTool::OnSceneInput(const SceneInput& input) {
  MeshAnnotationSession* session = workspace_.mesh_annotation();
  if (session == nullptr) return false;
  const MeshToolSettings& settings = workspace_.mesh_tools();
  using Mode = MeshToolSettings::Mode;
  cursor_ = input.pixel;
  MeshOp op;
  op.label = session->label();
  op.instance = session->instance();
  op.through = settings.through;
  switch (input.type) {
    case SceneInput::Type::kPress: {
      if (input.control) return false;  // Ctrl + drag turns the view
      if (!MakeView(input)) return false;
      path_ = {input.pixel};
      if (settings.mode == Mode::kBrush) {
        stroke_ = (stroke_ + 1) | (std::uint64_t{1} << 62);  // nonzero, distinct per stroke
        op.kind = MeshOp::Kind::kBrush;
        op.points = path_;
        op.radius = settings.radius_px;
        session->Apply(op, &*view_, stroke_);
        return true;
      }
      if (settings.mode == Mode::kLasso) return true;
      const int face = FaceAt(input.pixel);
      if (face < 0) {
        workspace_.Report("no face of the mesh under the cursor");
        return true;
      }
      if (settings.mode == Mode::kEyedropper) {
        const int label = session->annotation().labels[face];
        if (session->labels().IsClass(label)) {
          session->SetLabel(label);
          workspace_.Report("class " + session->labels().at(label).name);
        } else {
          workspace_.Report("that face is unlabelled");
        }
        return true;
      }
      op.kind = settings.mode == Mode::kFill ? MeshOp::Kind::kFill : MeshOp::Kind::kPlane;
      op.face = face;
      op.angle_deg = settings.angle_deg;
      op.distance = settings.distance_m;
      const size_t changed = session->Apply(op);
      workspace_.Report(std::string(MeshToolModeName(settings.mode)) + ": " +
                        std::to_string(changed) + " faces");
      return true;
    }
    case SceneInput::Type::kMove: {
      if (!view_ || path_.empty()) return false;
      const cv::Point2d step = input.pixel - path_.back();
      if (std::hypot(step.x, step.y) < 1.0) return true;
      if (settings.mode == Mode::kBrush) {
        op.kind = MeshOp::Kind::kBrush;
        op.points = {path_.back(), input.pixel};
        op.radius = settings.radius_px;
        session->Apply(op, &*view_, stroke_);
      }
      path_.push_back(input.pixel);
      return true;
    }
    case SceneInput::Type::kRelease: {
      if (!view_) return false;
      if (settings.mode == Mode::kLasso && path_.size() >= 3) {
        op.kind = MeshOp::Kind::kLasso;
        op.points = path_;
        const size_t changed = session->Apply(op, &*view_);
        workspace_.Report("lasso: " + std::to_string(changed) + " faces");
      }
      path_.clear();
      view_.reset();
      return true;
    }
  }
  return false;
}

ToolPreview MeshLabelTool::ScenePreview() const {
  ToolPreview preview;
  const MeshToolSettings& settings = workspace_.mesh_tools();
  preview.cursor = cursor_;
  if (settings.mode == MeshToolSettings::Mode::kBrush) preview.radius = settings.radius_px;
  if (settings.mode == MeshToolSettings::Mode::kLasso) {
    preview.path = path_;
    preview.closed = true;
  }
  return preview;
}

bool MeshLabelTool::OnKey(int key) {
  MeshToolSettings& settings = workspace_.mesh_tools();
  if (key == Qt::Key_BracketLeft || key == Qt::Key_BracketRight) {
    settings.radius_px =
        std::clamp(settings.radius_px * (key == Qt::Key_BracketLeft ? 0.8 : 1.25), 1.0, 500.0);
    workspace_.Report("brush radius " + std::to_string(std::lround(settings.radius_px)) + " px");
    return true;
  }
  return false;
}

}  // namespace semap::ui
