#pragma once
// Colours of a mesh for the 3D view: per face by class label, per vertex by the fused RGB, per
// vertex by height above the lowest point, or per face by the semantic3d stage's confidence
// (the face's share of its pixel votes, TriangleMesh::face_quality): height on turbo,
// confidence on its own ramp (ConfidenceColor), both over [0, 1].

#include <string>
#include <vector>

#include "core/label_set.h"
#include "core/mesh.h"

namespace semap::ui {

enum class MeshColoring { kLabel, kRgb, kHeight, kConfidence };

struct MeshColors {
  bool per_face = false;    ///< one colour per face, else per vertex
  std::vector<Rgb> colors;  ///< RGB
};

/// "label", "rgb", "height" or "confidence"; throws semap::Error naming the word otherwise.
MeshColoring ParseMeshColoring(const std::string& word);
const char* MeshColoringName(MeshColoring coloring);

/// Whether `mesh` carries what `coloring` needs (labels, vertex colours, one confidence per
/// face in `face_confidence`; height always works).
bool CanColor(const TriangleMesh& mesh, MeshColoring coloring,
              const std::vector<float>& face_confidence = {});
/// `requested` when possible, else the first of label, rgb, height the mesh supports.
MeshColoring BestColoring(const TriangleMesh& mesh, MeshColoring requested,
                          const std::vector<float>& face_confidence = {});

/// Colours `mesh`; requires CanColor(mesh, coloring, face_confidence). Label ids outside
/// `labels` get the void colour (or grey when the set has no void).
MeshColors ColorMesh(const TriangleMesh& mesh, MeshColoring coloring, const LabelSet& labels,
                     const std::vector<float>& face_confidence = {});

/// One colour per label id 0..255: the classes' colours, the void colour (or grey) elsewhere.
std::vector<Rgb> LabelPalette(const LabelSet& labels);

/// Turbo colour of t in [0, 1] (clamped): heights.
Rgb TurboColor(double t);
/// The confidence ramp (plasma: deep blue at 0, yellow at 1) of t in [0, 1] (clamped), for the
/// mesh's vote share and the octree's class probability. Chosen to stay clear of every class
/// colour in resources/labels, where turbo's 1.0 is camvid's "building".
Rgb ConfidenceColor(double t);

}  // namespace semap::ui
