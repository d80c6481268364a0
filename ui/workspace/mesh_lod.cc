#include "ui/workspace/mesh_lod.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>
#include <unordered_set>

#include "core/error.h"

namespace semap::ui {

Eigen::Vector3i LodDivisions(const TriangleMesh& mesh, std::size_t target_faces) {
  Eigen::AlignedBox3f box;
  for (const Eigen::Vector3f& v : mesh.vertices) box.extend(v);
  double area = 0;
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3f a = mesh.vertices[f[0]], b = mesh.vertices[f[1]], c = mesh.vertices[f[2]];
    area += 0.5 * static_cast<double>((b - a).cross(c - a).norm());
  }
  Eigen::Vector3i divisions = Eigen::Vector3i::Ones();
  if (box.isEmpty() || area <= 0 || target_faces == 0) return divisions;
  const double side = std::sqrt(2 * area / static_cast<double>(target_faces));
  for (int axis = 0; axis < 3; ++axis) {
    const double cells = std::ceil(box.sizes()[axis] / side);
    divisions[axis] = static_cast<int>(std::clamp(cells, 1.0, 2048.0));
  }
  return divisions;
}

MeshProxy ClusterMesh(const TriangleMesh& mesh, const MeshColors& colors,
                      const Eigen::Vector3i& divisions) {
  SEMAP_CHECK(colors.colors.size() == (colors.per_face ? mesh.num_faces() : mesh.num_vertices()))
      << colors.colors.size();
  MeshProxy proxy;
  proxy.colors.per_face = colors.per_face;
  if (mesh.faces.empty()) return proxy;
  Eigen::AlignedBox3f box;
  for (const Eigen::Vector3f& v : mesh.vertices) box.extend(v);
  const Eigen::Vector3f scale = divisions.cast<float>().cwiseQuotient(box.sizes().cwiseMax(1e-6f));
  // Bin of every vertex, and per bin the sums for its mean position and colour.
  std::unordered_map<std::int64_t, int> bin_index;
  std::vector<int> vertex_bin(mesh.num_vertices());
  std::vector<Eigen::Vector3d> sums;
  std::vector<Eigen::Vector3d> color_sums;
  std::vector<int> counts;
  for (size_t i = 0; i < mesh.num_vertices(); ++i) {
    const Eigen::Vector3i cell = ((mesh.vertices[i] - box.min()).cwiseProduct(scale))
                                     .cast<int>()
                                     .cwiseMin(divisions - Eigen::Vector3i::Ones());
    const std::int64_t key = (std::int64_t{cell.z()} * 2049 + cell.y()) * 2049 + cell.x();
    const auto [it, added] = bin_index.try_emplace(key, static_cast<int>(sums.size()));
    if (added) {
      sums.emplace_back(Eigen::Vector3d::Zero());
      color_sums.emplace_back(Eigen::Vector3d::Zero());
      counts.push_back(0);
    }
    const int b = it->second;
    vertex_bin[i] = b;
    sums[b] += mesh.vertices[i].cast<double>();
    if (!colors.per_face) {
      const Rgb& c = colors.colors[i];
      color_sums[b] += Eigen::Vector3d(c[0], c[1], c[2]);
    }
    ++counts[b];
  }
  proxy.mesh.vertices.reserve(sums.size());
  for (size_t b = 0; b < sums.size(); ++b) {
    proxy.mesh.vertices.push_back((sums[b] / counts[b]).cast<float>());
    if (!colors.per_face) {
      const Eigen::Vector3d c = color_sums[b] / counts[b];
      proxy.colors.colors.push_back({static_cast<uint8_t>(std::lround(c[0])),
                                     static_cast<uint8_t>(std::lround(c[1])),
                                     static_cast<uint8_t>(std::lround(c[2]))});
    }
  }
  struct TripleHash {
    size_t operator()(const std::array<int, 3>& t) const {
      return (static_cast<size_t>(t[0]) * 73856093u) ^ (static_cast<size_t>(t[1]) * 19349663u) ^
             (static_cast<size_t>(t[2]) * 83492791u);
    }
  };
  std::unordered_set<std::array<int, 3>, TripleHash> kept;
  for (size_t f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3i& face = mesh.faces[f];
    const Eigen::Vector3i bins(vertex_bin[face[0]], vertex_bin[face[1]], vertex_bin[face[2]]);
    if (bins[0] == bins[1] || bins[1] == bins[2] || bins[0] == bins[2]) continue;
    // One face per bin triple, whatever its winding or starting corner.
    std::array<int, 3> sorted = {bins[0], bins[1], bins[2]};
    std::sort(sorted.begin(), sorted.end());
    if (!kept.insert(sorted).second) continue;
    proxy.mesh.faces.push_back(bins);
    if (colors.per_face) proxy.colors.colors.push_back(colors.colors[f]);
  }
  return proxy;
}

}  // namespace semap::ui
