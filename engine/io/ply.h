#pragma once
// Binary little-endian PLY for meshes and point clouds, readable by MeshLab, CloudCompare and
// Open3D. Vertices: float x,y,z [uchar red,green,blue]; faces: list uchar int vertex_indices
// [uchar label] [uint instance] [float quality]. ASCII and big-endian PLY are read as well;
// binary little-endian files with fixed-size records (scalar properties, triangles), which is
// what Semap writes, are read field by field at known offsets instead of value by value.

#include <filesystem>
#include <memory>

#include "core/mesh.h"

namespace semap {

void WritePly(const std::filesystem::path& path, const TriangleMesh& mesh);
void WritePly(const std::filesystem::path& path, const PointCloud& cloud);

/// Writes a coloured mesh too large to hold in memory piece by piece, in WritePly's format:
/// vertices and faces go to two temporary files beside `path`; Commit() writes the header and
/// both bodies into `path` atomically. Without Commit() nothing is left behind.
class PlyMeshStream {
 public:
  /// Throws semap::Error naming `path` when its folder cannot be written.
  explicit PlyMeshStream(std::filesystem::path path);
  ~PlyMeshStream();
  PlyMeshStream(const PlyMeshStream&) = delete;
  PlyMeshStream& operator=(const PlyMeshStream&) = delete;

  /// Returns the index of the new vertex.
  int AddVertex(const Eigen::Vector3f& position, const std::array<uint8_t, 3>& rgb);
  /// Indices of vertices added before.
  void AddFace(const Eigen::Vector3i& face);
  size_t num_vertices() const { return num_vertices_; }
  size_t num_faces() const { return num_faces_; }
  void Commit();

 private:
  struct Body;
  std::filesystem::path path_;
  std::unique_ptr<Body> vertices_, faces_;
  size_t num_vertices_ = 0, num_faces_ = 0;
};

/// Reads vertices (and colours, "label" vertex property for clouds) and triangular faces (and
/// "label"/"instance"/"quality" face properties; polygons are fan-triangulated). Throws
/// semap::Error naming the file when malformed, truncated, or when a face indexes a missing vertex.
TriangleMesh ReadPlyMesh(const std::filesystem::path& path);
PointCloud ReadPlyPointCloud(const std::filesystem::path& path);

}  // namespace semap
