#include "ui/workspace/mesh_tools.h"

#include <Qt>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <tuple>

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
    case MeshToolSettings::Mode::kBox:
      return "box";
    case MeshToolSettings::Mode::kEyedropper:
      return "eyedropper";
  }
  return "";
}

std::pair<Eigen::Vector3d, Eigen::Vector3d> DraggedBox(const Eigen::Vector3d& a,
                                                       const Eigen::Vector3d& b,
                                                       const MeshToolSettings& settings,
                                                       bool below) {
  Eigen::Vector3d min = a.cwiseMin(b), max = a.cwiseMax(b);
  // y points down: the lower point has the larger y.
  const double ground = max.y();
  min.y() = std::min(min.y(), ground) - settings.box_height_m;
  max.y() = below ? ground + settings.box_height_m : ground - settings.box_floor_m;
  return {min, max};
}

namespace {

// The edges of the world box [min, max] seen by `view`, clipped to what lies in front of it.
ToolPreview::Segments BoxOutline(const Eigen::Vector3d& min, const Eigen::Vector3d& max,
                                 const MeshView& view) {
  constexpr double kNear = 0.05;  // metres in front of the camera
  const auto corner = [&](int k) {
    const Eigen::Vector3d world((k & 1) ? max.x() : min.x(), (k & 2) ? max.y() : min.y(),
                                (k & 4) ? max.z() : min.z());
    return Eigen::Vector3d(view.cam_from_world * world);
  };
  ToolPreview::Segments outline;
  for (int k = 0; k < 8; ++k) {
    for (const int axis : {1, 2, 4}) {
      if ((k & axis) != 0) continue;
      Eigen::Vector3d p = corner(k), q = corner(k | axis);
      if (p.z() < kNear && q.z() < kNear) continue;
      if (p.z() < kNear) std::swap(p, q);
      if (q.z() < kNear) q = p + (q - p) * ((p.z() - kNear) / (p.z() - q.z()));
      const Vec2 u = view.camera.Project(p), v = view.camera.Project(q);
      outline.emplace_back(cv::Point2d(u.x(), u.y()), cv::Point2d(v.x(), v.y()));
    }
  }
  return outline;
}

}  // namespace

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

std::optional<Eigen::Vector3d> MeshLabelTool::SurfaceAt(cv::Point2d pixel) const {
  if (!view_) return std::nullopt;
  const cv::Mat& depth = view_->depth;
  const int u0 = static_cast<int>(std::lround(pixel.x)),
            v0 = static_cast<int>(std::lround(pixel.y));
  constexpr int kRadius = 4;  // as FaceNear
  double best = kRadius * kRadius + 1;
  std::optional<Eigen::Vector3d> point;
  for (int v = std::max(0, v0 - kRadius); v <= std::min(depth.rows - 1, v0 + kRadius); ++v) {
    for (int u = std::max(0, u0 - kRadius); u <= std::min(depth.cols - 1, u0 + kRadius); ++u) {
      const float z = depth.at<float>(v, u);
      const double d2 = (u - u0) * (u - u0) + (v - v0) * (v - v0);
      if (!std::isfinite(z) || d2 >= best) continue;
      best = d2;
      point = view_->cam_from_world.inverse() * view_->camera.Unproject(u, v, z);
    }
  }
  return point;
}

bool MeshLabelTool::DragBox(cv::Point2d pixel) {
  const std::optional<Eigen::Vector3d> corner = SurfaceAt(pixel);
  if (!corner || !box_) return false;
  std::tie(box_->min, box_->max) =
      DraggedBox(box_->anchor, *corner, workspace_.mesh_tools(), box_->below);
  box_->outline = BoxOutline(box_->min, box_->max, *view_);
  return true;
}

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
      if (settings.mode == Mode::kBox) {
        const std::optional<Eigen::Vector3d> anchor = SurfaceAt(input.pixel);
        if (!anchor) {
          workspace_.Report("box: press on the mesh, drag to the opposite corner");
          view_.reset();
          return true;
        }
        box_ = Box{*anchor, *anchor, *anchor, input.shift, {}};
        DragBox(input.pixel);
        return true;
      }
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
      if (settings.mode == Mode::kBox) DragBox(input.pixel);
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
      if (settings.mode == Mode::kBox && box_) {
        DragBox(input.pixel);
        op.kind = MeshOp::Kind::kBox;
        op.min = box_->min;
        op.max = box_->max;
        const size_t changed = session->Apply(op);
        const Eigen::Vector3d size = box_->max - box_->min;
        char text[96];
        std::snprintf(text, sizeof(text), "box %.1f x %.1f x %.1f m: %zu faces", size.x(), size.y(),
                      size.z(), changed);
        workspace_.Report(text);
      }
      box_.reset();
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
  if (box_) preview.segments = box_->outline;
  return preview;
}

bool MeshLabelTool::OnKey(int key, bool /*shift*/) {
  MeshToolSettings& settings = workspace_.mesh_tools();
  if ((key == Qt::Key_BracketLeft || key == Qt::Key_BracketRight) &&
      settings.mode == MeshToolSettings::Mode::kBox) {
    settings.box_height_m =
        std::clamp(settings.box_height_m * (key == Qt::Key_BracketLeft ? 0.8 : 1.25), 0.1, 100.0);
    char text[48];
    std::snprintf(text, sizeof(text), "box height %.2f m", settings.box_height_m);
    workspace_.Report(text);
    return true;
  }
  if (key == Qt::Key_BracketLeft || key == Qt::Key_BracketRight) {
    settings.radius_px =
        std::clamp(settings.radius_px * (key == Qt::Key_BracketLeft ? 0.8 : 1.25), 1.0, 500.0);
    workspace_.Report("brush radius " + std::to_string(std::lround(settings.radius_px)) + " px");
    return true;
  }
  return false;
}

}  // namespace semap::ui
