#include <qnamespace.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/error.h"
#include "ui/workspace/tool.h"
#include "ui/workspace/workspace.h"

namespace semap::ui {

namespace {

std::string DescribeVoxel(const SceneModel& model, const VoxelSet& voxels, int voxel) {
  std::ostringstream out;
  out.precision(2);
  const Eigen::Vector3f& c = voxels.centres[voxel];
  out << std::fixed << "voxel of " << voxels.sizes[voxel] << " m at (" << c.x() << ", " << c.y()
      << ", " << c.z() << ")";
  const int id = voxels.labels[voxel];
  if (voxels.free[voxel] != 0) {
    out << ", free";
  } else if (model.labels().IsClass(id)) {
    out << ", class: " << model.labels().at(id).name << ", confidence " << voxels.confidence[voxel];
  } else {
    out << ", occupied, unlabelled";
  }
  return out.str();
}

std::string DescribeFace(const SceneModel& model, const TriangleMesh& mesh, int face,
                         const Vec3& point, const std::vector<float>& face_confidence) {
  std::ostringstream out;
  out.precision(2);
  out << std::fixed << "face " << face << " at (" << point.x() << ", " << point.y() << ", "
      << point.z() << ")";
  if (face >= 0 && static_cast<size_t>(face) < mesh.face_labels.size()) {
    const int id = mesh.face_labels[face];
    const LabelSet& labels = model.labels();
    const bool known = labels.IsClass(id) || (labels.has_void() && id == labels.void_id());
    out << ", class: " << (known ? labels.at(id).name : "id " + std::to_string(id));
  }
  if (face >= 0 && face_confidence.size() == mesh.num_faces()) {
    out << ", confidence " << face_confidence[face];
  }
  int nearest = -1;
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < model.trajectory().size(); ++i) {
    const double d = (model.trajectory()[i].translation() - point).squaredNorm();
    if (d < best) best = d, nearest = static_cast<int>(i);
  }
  if (nearest >= 0) out << ", nearest frame: " << nearest << " (" << std::sqrt(best) << " m)";
  return out.str();
}

}  // namespace

bool InspectTool::OnImage(const ImageInput& input) {
  if (input.type != ImageInput::Type::kPress || !input.left) return false;
  const FrameImages* frame = workspace_.frame();
  if (frame == nullptr || frame->left.empty()) return false;
  const cv::Point uv(static_cast<int>(std::lround(input.pixel.x)),
                     static_cast<int>(std::lround(input.pixel.y)));
  if (uv.x < 0 || uv.y < 0 || uv.x >= frame->left.cols || uv.y >= frame->left.rows) return false;
  workspace_.Report(DescribePixel(*frame, workspace_.model().labels(), uv));
  return true;
}

bool InspectTool::OnScenePick(const ScenePick& pick) {
  if (!workspace_.is_open()) return false;
  const SceneModel& model = workspace_.model();
  std::string text;
  switch (pick.kind) {
    case ScenePick::Kind::kNothing:
      workspace_.Report("nothing under the cursor");
      return true;
    case ScenePick::Kind::kCamera:
      workspace_.Report("camera of frame " + std::to_string(pick.frame) +
                        " (double-click to go there)");
      return true;
    case ScenePick::Kind::kMeshFace:
      if (const auto mesh = workspace_.mesh()) {
        text = mesh->name + " mesh: " +
               DescribeFace(model, *mesh->mesh, pick.face, pick.point, mesh->mesh->face_quality);
      }
      break;
    case ScenePick::Kind::kMapCell:
      if (const GroundMapLayer* map = workspace_.ground_map()) {
        if (const auto cell = map->CellAt(pick.point.x(), pick.point.z())) {
          text = DescribeMapCell(*cell, map->labels());
        }
      }
      break;
    case ScenePick::Kind::kVoxel:
      text = "octree " + DescribeVoxel(model, workspace_.voxels(), pick.voxel);
      break;
  }
  // A surface point: a marker, and the distance from the previous one.
  std::vector<Vec3> markers = workspace_.markers();
  if (markers.size() == 2) markers.erase(markers.begin());
  markers.push_back(pick.point);
  if (markers.size() == 2) {
    std::ostringstream distance;
    distance.precision(2);
    distance << std::fixed << "; " << (markers[1] - markers[0]).norm()
             << " m from the previous pick (Esc clears)";
    text += distance.str();
  }
  workspace_.SetMarkers(std::move(markers));
  if (!text.empty()) workspace_.Report(text);
  return true;
}

bool InspectTool::OnKey(int key, bool /*shift*/) {
  if (key != Qt::Key_Escape || workspace_.markers().empty()) return false;
  workspace_.SetMarkers({});
  workspace_.Report("markers cleared");
  return true;
}

}  // namespace semap::ui
