#pragma once
// Colours of a mesh for the 3D view: per face by class label, per vertex by the fused RGB, or
// per vertex by height above the lowest point (turbo colour map).

#include <string>
#include <vector>

#include "core/label_set.h"
#include "core/mesh.h"

namespace semap::ui {

enum class MeshColoring { kLabel, kRgb, kHeight };

struct MeshColors {
  bool per_face = false;    ///< one colour per face, else per vertex
  std::vector<Rgb> colors;  ///< RGB
};

/// "label", "rgb" or "height"; throws semap::Error naming the word otherwise.
MeshColoring ParseMeshColoring(const std::string& word);
const char* MeshColoringName(MeshColoring coloring);

/// Whether `mesh` carries what `coloring` needs (labels, vertex colours; height always works).
bool CanColor(const TriangleMesh& mesh, MeshColoring coloring);
/// `requested` when possible, else the first of label, rgb, height the mesh supports.
MeshColoring BestColoring(const TriangleMesh& mesh, MeshColoring requested);

/// Colours `mesh`; requires CanColor(mesh, coloring). Label ids outside `labels` get the void
/// colour (or grey when the set has no void).
MeshColors ColorMesh(const TriangleMesh& mesh, MeshColoring coloring, const LabelSet& labels);

/// One colour per label id 0..255: the classes' colours, the void colour (or grey) elsewhere.
std::vector<Rgb> LabelPalette(const LabelSet& labels);

/// Turbo colour of t in [0, 1] (clamped).
Rgb TurboColor(double t);

}  // namespace semap::ui
