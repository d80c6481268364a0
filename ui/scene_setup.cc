#include "ui/scene_setup.h"

#include <algorithm>
#include <limits>
#include <sstream>

#include "core/error.h"

namespace semap::ui {

std::optional<size_t> ChooseMesh(const SceneModel& model, const std::string& name,
                                 MeshColoring coloring) {
  const auto& meshes = model.meshes();
  if (!name.empty()) {
    std::string known;
    for (size_t i = 0; i < meshes.size(); ++i) {
      if (meshes[i].name == name) return i;
      known += (known.empty() ? "" : ", ") + meshes[i].name;
    }
    throw Error(model.source(),
                "has no mesh \"" + name + "\" (meshes: " + (known.empty() ? "none" : known) + ")");
  }
  if (meshes.empty()) return std::nullopt;
  // Face labels: the world's and the semantic stages' meshes; confidence: semantic3d's; the
  // fusion mesh carries RGB.
  if (coloring == MeshColoring::kLabel || coloring == MeshColoring::kConfidence) {
    for (size_t i = 0; i < meshes.size(); ++i) {
      if (meshes[i].name == "world" || meshes[i].name.find("semantic") != std::string::npos) {
        return i;
      }
    }
  }
  return 0;
}

int FrustumStride(int num_frames) { return std::max(1, (num_frames + 149) / 150); }

void ShowTrajectory(const SceneModel& model, SceneRenderer& scene) {
  PinholeCamera intrinsics;
  if (model.dataset()) intrinsics = model.dataset()->rig().left;
  const auto& poses = model.trajectory();
  const int n = static_cast<int>(poses.size());
  const int stride = FrustumStride(n);
  // Frustums about half as deep as the gap between drawn ones, so that they do not overlap.
  const double spacing = n > 1 ? PathLength(poses) / (n - 1) * stride : 1.0;
  scene.SetTrajectory(poses, intrinsics, std::clamp(0.5 * spacing, 0.3, 2.0), stride);
}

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

}  // namespace semap::ui
