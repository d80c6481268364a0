#pragma once
// Triangle meshes and point clouds as plain arrays (struct of arrays), the exchange type between
// fusion, semantic3d, synth, io and the viewer.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

namespace semap {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::array<uint8_t, 3>> vertex_colors;  ///< RGB, empty or one per vertex
  std::vector<Eigen::Vector3i> faces;                 ///< counter-clockwise seen from outside
  std::vector<uint8_t> face_labels;                   ///< class id, empty or one per face
  std::vector<uint32_t> face_instances;               ///< instance id, empty or one per face
  /// Per-face confidence in [0, 1] (the semantic3d stage's share of the face's pixel votes, the
  /// PLY face "quality"), empty or one per face.
  std::vector<float> face_quality;

  size_t num_vertices() const { return vertices.size(); }
  size_t num_faces() const { return faces.size(); }
  /// Appends `other`, offsetting its face indices; per-element arrays must be present in both
  /// or in neither.
  void Append(const TriangleMesh& other);
};

struct PointCloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<std::array<uint8_t, 3>> colors;  ///< RGB, empty or one per point
  std::vector<uint8_t> labels;                 ///< empty or one per point
};

}  // namespace semap
