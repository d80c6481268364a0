#include "core/mesh.h"

#include "core/error.h"

namespace semap {

void TriangleMesh::Append(const TriangleMesh& other) {
  SEMAP_CHECK(vertex_colors.empty() == other.vertex_colors.empty() || vertices.empty());
  SEMAP_CHECK(face_labels.empty() == other.face_labels.empty() || faces.empty());
  SEMAP_CHECK(face_instances.empty() == other.face_instances.empty() || faces.empty());
  SEMAP_CHECK(face_quality.empty() == other.face_quality.empty() || faces.empty());
  const int offset = static_cast<int>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  vertex_colors.insert(vertex_colors.end(), other.vertex_colors.begin(), other.vertex_colors.end());
  for (const auto& f : other.faces) faces.push_back(f.array() + offset);
  face_labels.insert(face_labels.end(), other.face_labels.begin(), other.face_labels.end());
  face_instances.insert(face_instances.end(), other.face_instances.begin(),
                        other.face_instances.end());
  face_quality.insert(face_quality.end(), other.face_quality.begin(), other.face_quality.end());
}

}  // namespace semap
