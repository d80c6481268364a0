#pragma once
// Reading a mesh for the 3D view: the geometry, colours and labels of io/ply.h plus the face
// "quality" the semantic3d stage writes (its share of the face's pixel votes, the confidence
// colouring), fast for the binary little-endian PLYs Semap writes.
//
// Those PLYs have fixed-size records (scalar properties and a 3-vertex face list), so the
// reader copies fields at known offsets instead of decoding value by value: 0.29-0.43 s instead
// of 0.74-1.07 s for the demo's 1.3M-face mesh (docs/viewer.md). Any other PLY
// (ASCII, big-endian, polygons, other list properties) goes through ReadPlyMesh, without a
// confidence.

#include <filesystem>
#include <vector>

#include "core/mesh.h"

namespace semap::ui {

struct ViewerMesh {
  TriangleMesh mesh;
  std::vector<float> face_confidence;  ///< one per face from the "quality" property, or empty
};

/// Throws semap::Error naming `path` when it is malformed or truncated, or when a face refers
/// to a vertex that does not exist.
ViewerMesh ReadViewerMesh(const std::filesystem::path& path);

}  // namespace semap::ui
