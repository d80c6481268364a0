#include "ui/workspace/scene_edit_tool.h"

#include <Qt>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "semantic3d/face_buffer.h"
#include "ui/workspace/workspace.h"

namespace semap::ui {

std::optional<Eigen::Vector3d> RayOnGround(const PinholeCamera& camera, const Pose& world_from_cam,
                                           cv::Point2d pixel, double ground_y) {
  const Eigen::Vector3d direction =
      world_from_cam.linear() * camera.Unproject(pixel.x, pixel.y, 1.0);
  const Eigen::Vector3d eye = world_from_cam.translation();
  if (std::abs(direction.y()) < 1e-9) return std::nullopt;
  const double t = (ground_y - eye.y()) / direction.y();
  if (t <= 0) return std::nullopt;
  return eye + t * direction;
}

void SceneEditTool::Edit(const Eigen::Vector3d& translate, double rotate_deg) {
  SceneEditSession* session = workspace_.scene_edit();
  if (session == nullptr) return;
  if (!session->selected()) {
    workspace_.Report("select a vehicle first: click it");
    return;
  }
  SceneEdit edit;
  edit.op = SceneEdit::Op::kMove;
  edit.instance = *session->selected();
  edit.translate = translate;
  edit.rotate_deg = rotate_deg;
  std::string message;
  const bool done = session->Apply(edit, &message);
  char text[128];
  std::snprintf(text, sizeof(text), "instance %u: moved %.2f, %.2f m, turned %.0f deg",
                edit.instance, translate.x(), translate.z(), rotate_deg);
  workspace_.Report(done ? text + (message.empty() ? "" : "; " + message) : message);
}

bool SceneEditTool::OnImage(const ImageInput& input) {
  SceneEditSession* session = workspace_.scene_edit();
  if (session == nullptr || input.type != ImageInput::Type::kPress || !input.left) return false;
  const std::optional<uint32_t> id = session->InstanceAt(workspace_.current_frame(), input.pixel);
  const MeshInstance* instance = id ? session->Find(*id) : nullptr;
  if (instance == nullptr || !instance->vehicle) {
    session->Select(std::nullopt);
    workspace_.Report("no vehicle there");
    return true;
  }
  session->Select(id);
  workspace_.Report("instance " + std::to_string(*id) + " selected");
  return true;
}

bool SceneEditTool::OnScenePick(const ScenePick& pick) {
  SceneEditSession* session = workspace_.scene_edit();
  if (session == nullptr) return false;
  if (pick.kind != ScenePick::Kind::kMeshFace || pick.face < 0 ||
      pick.face >= static_cast<int>(session->mesh()->num_faces())) {
    session->Select(std::nullopt);
    workspace_.Report("nothing of the scene there: click a vehicle of the mesh");
    return true;
  }
  const uint32_t id = session->mesh()->face_instances[pick.face];
  const MeshInstance* instance = id > 0 ? session->Find(id) : nullptr;
  if (instance == nullptr || !instance->vehicle) {
    session->Select(std::nullopt);
    ground_point_ = pick.point;
    char text[96];
    std::snprintf(text, sizeof(text), "ground point %.1f, %.1f, %.1f (Insert puts a car there)",
                  pick.point.x(), pick.point.y(), pick.point.z());
    workspace_.Report(text);
    return true;
  }
  session->Select(id);
  const Eigen::Vector3d size = instance->hi - instance->lo;
  char text[128];
  std::snprintf(text, sizeof(text),
                "instance %u (%s) selected: %.1f x %.1f x %.1f m; arrows move, R turns, Delete "
                "removes",
                id, session->labels().at(instance->label).name.c_str(), size.x(), size.y(),
                size.z());
  workspace_.Report(text);
  return true;
}

bool SceneEditTool::OnSceneInput(const SceneInput& input) {
  SceneEditSession* session = workspace_.scene_edit();
  if (session == nullptr) return false;
  switch (input.type) {
    case SceneInput::Type::kPress: {
      drag_.reset();
      if (input.control || !session->selected()) return false;
      const MeshInstance* selected = session->Find(*session->selected());
      if (selected == nullptr) return false;
      // A drag starts on the selected vehicle, else the press is the camera's (or a pick).
      Drag drag;
      try {
        std::tie(drag.camera, drag.world_from_cam) =
            PinholeOfView(input.camera, input.width, input.height);
      } catch (const Error&) {
        return false;  // an orthographic view: no drag
      }
      FaceBufferOptions options;
      options.max_depth_m = 1e4;
      const FaceBuffer buffer =
          RenderFaceBuffer(*session->mesh(), drag.camera, drag.world_from_cam.inverse(), options);
      const int u = static_cast<int>(std::lround(input.pixel.x));
      const int v = static_cast<int>(std::lround(input.pixel.y));
      if (u < 0 || v < 0 || u >= buffer.face.cols || v >= buffer.face.rows) return false;
      const int face = buffer.face.at<int>(v, u);
      if (face < 0 || session->mesh()->face_instances[face] != selected->id) return false;
      drag.instance = selected->id;
      drag.ground_y = selected->hi.y();
      const auto start = RayOnGround(drag.camera, drag.world_from_cam, input.pixel, drag.ground_y);
      if (!start) return false;
      drag.start = drag.now = *start;
      drag_ = drag;
      return true;
    }
    case SceneInput::Type::kMove: {
      if (!drag_) return false;
      if (const auto at =
              RayOnGround(drag_->camera, drag_->world_from_cam, input.pixel, drag_->ground_y)) {
        drag_->now = *at;
      }
      return true;
    }
    case SceneInput::Type::kRelease: {
      if (!drag_) return false;
      Eigen::Vector3d delta = drag_->now - drag_->start;
      delta.y() = 0;
      drag_.reset();
      if (delta.norm() > 0.01) Edit(delta, 0);
      return true;
    }
  }
  return false;
}

ToolPreview SceneEditTool::ScenePreview() const {
  ToolPreview preview;
  const SceneEditSession* session = workspace_.scene_edit();
  if (!drag_ || session == nullptr) return preview;
  const MeshInstance* instance = session->Find(drag_->instance);
  if (instance == nullptr) return preview;
  // The box where the vehicle would land.
  Eigen::Vector3d delta = drag_->now - drag_->start;
  delta.y() = 0;
  const Pose cam_from_world = drag_->world_from_cam.inverse();
  const Eigen::Vector3d lo = instance->lo + delta, hi = instance->hi + delta;
  for (int k = 0; k < 8; ++k) {
    for (const int axis : {1, 2, 4}) {
      if ((k & axis) != 0) continue;
      const auto corner = [&](int c) {
        return Eigen::Vector3d(cam_from_world * Eigen::Vector3d((c & 1) ? hi.x() : lo.x(),
                                                                (c & 2) ? hi.y() : lo.y(),
                                                                (c & 4) ? hi.z() : lo.z()));
      };
      const Eigen::Vector3d a = corner(k), b = corner(k | axis);
      if (a.z() <= 0.05 || b.z() <= 0.05) continue;
      const Vec2 p = drag_->camera.Project(a), q = drag_->camera.Project(b);
      preview.segments.emplace_back(cv::Point2d(p.x(), p.y()), cv::Point2d(q.x(), q.y()));
    }
  }
  return preview;
}

bool SceneEditTool::OnKey(int key, bool shift) {
  if (workspace_.scene_edit() == nullptr) return false;
  const double step = shift ? 1.0 : 0.1;
  switch (key) {
    case Qt::Key_Left:
      Edit({-step, 0, 0}, 0);
      return true;
    case Qt::Key_Right:
      Edit({step, 0, 0}, 0);
      return true;
    case Qt::Key_Up:
      Edit({0, 0, step}, 0);
      return true;
    case Qt::Key_Down:
      Edit({0, 0, -step}, 0);
      return true;
    case Qt::Key_R:
      Edit(Eigen::Vector3d::Zero(), shift ? -5 : 5);
      return true;
    case Qt::Key_Delete:
    case Qt::Key_Backspace: {
      SceneEditSession* session = workspace_.scene_edit();
      if (!session->selected()) {
        workspace_.Report("select a vehicle first: click it");
        return true;
      }
      SceneEdit edit;
      edit.op = SceneEdit::Op::kDelete;
      edit.instance = *session->selected();
      std::string message;
      workspace_.Report(session->Apply(edit, &message)
                            ? "instance " + std::to_string(edit.instance) + " deleted"
                            : message);
      return true;
    }
    default:
      return false;
  }
}

}  // namespace semap::ui
