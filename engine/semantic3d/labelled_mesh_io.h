#pragma once
// The labelled mesh on disk: binary little-endian PLY readable by MeshLab, CloudCompare and
// Open3D (and by io/ply.h's ReadPlyMesh):
//   element vertex: float x y z, uchar red green blue (the label's colour), uchar label
//   element face:   list uchar int vertex_indices, uchar label, uchar red green blue,
//                   float quality (share of the face's pixel votes for its label; MeshLab shows
//                   it as face quality), and when given uint instance (the instance id of a
//                   countable class's face, 0 = none)
// Void labels get the label set's void colour.

#include <cstdint>
#include <filesystem>
#include <vector>

#include "core/label_set.h"
#include "core/mesh.h"

namespace semap {

struct LabelledMesh {
  /// face_labels and vertex_colors filled; face_quality and face_instances when in the file
  TriangleMesh mesh;
  std::vector<uint8_t> vertex_labels;  ///< one per vertex
};

/// Writes atomically. Throws semap::Error naming `path` when the per-element arrays do not
/// match the mesh or the folder cannot be written.
void WriteLabelledMesh(const std::filesystem::path& path, const TriangleMesh& mesh,
                       const std::vector<uint8_t>& face_labels,
                       const std::vector<uint8_t>& vertex_labels,
                       const std::vector<float>& face_confidence, const LabelSet& labels,
                       const std::vector<uint32_t>& face_instances = {});

/// The same for a mesh carrying its face labels (and instances, and quality, when it has
/// them): each vertex takes the class of the last face using it, the confidence is
/// face_quality or 1.
void WriteLabelledMesh(const std::filesystem::path& path, const TriangleMesh& mesh,
                       const LabelSet& labels);

/// Reads a labelled mesh (any PLY with a face "label"; vertex labels are optional and void when
/// absent; the confidence is in mesh.face_quality when the file has a "quality"). Throws
/// semap::Error naming `path` when it is malformed or has no face labels.
LabelledMesh ReadLabelledMesh(const std::filesystem::path& path, const LabelSet& labels);

}  // namespace semap
