#pragma once
// Binary little-endian PLY for meshes and point clouds, readable by MeshLab, CloudCompare and
// Open3D. Vertices: float x,y,z [uchar red,green,blue]; faces: list uchar int vertex_indices
// [uchar label] [uint instance]. ASCII and big-endian PLY are read as well.

#include <filesystem>

#include "core/mesh.h"

namespace semap {

void WritePly(const std::filesystem::path& path, const TriangleMesh& mesh);
void WritePly(const std::filesystem::path& path, const PointCloud& cloud);

/// Reads vertices (and colours, "label" vertex property for clouds) and triangular faces (and
/// "label"/"instance" face properties). Throws semap::Error naming the file when malformed,
/// truncated, or when a face indexes a missing vertex.
TriangleMesh ReadPlyMesh(const std::filesystem::path& path);
PointCloud ReadPlyPointCloud(const std::filesystem::path& path);

}  // namespace semap
