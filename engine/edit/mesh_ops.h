#pragma once
// Hand-labelling a 3D model: one MeshOp is one user action on a labelled mesh's faces (a
// screen-space brush stroke or lasso, a world-space box, a connected fill, a region grown by
// plane, instances from connected components, undo, redo). ComputeMeshEdit turns it into a
// FacePatch (the faces it changes, their labels and instances before and after) without
// changing anything, so that the caller applies it as an undoable command. The viewer's 3D
// tools, annotation scripts and the mesh journal all speak it.
//
// Face sets, exactly:
//  - lasso: the faces seen (by the view's face buffer: the nearest face of each pixel) by at
//    least one pixel inside the polygon (edit/label_tools.h's pixel rule), and, when the view
//    has its depth buffer, the faces too small to own a pixel: those reached from the seen ones
//    through shared edges whose centroid projects inside and is not hidden (its depth at most
//    2 % + 5 cm beyond the buffer's at its pixel); with `through`, every face whose centroid
//    projects inside the polygon, in front of the camera, hidden or not;
//  - brush: the same with the pixels within `radius` of the stroke (StrokePixels), and with
//    `through` the centroids within `radius` of it;
//  - box: the faces whose centroid lies in the axis-aligned world box [min, max];
//  - fill: the faces connected to `face` through shared edges, all of its label (instead of
//    `face`, a script may give "frame" and one point: the face seen there, or the nearest one
//    within 4 pixels, seeds it; so for plane);
//  - plane: the faces reached from `face` through shared edges whose normal is within
//    `angle_deg` of the seed face's (either side: fused meshes have no reliable orientation)
//    and whose centroid lies within `distance` metres of the seed face's plane;
//  - instances: each connected component (shared edges) of the faces of class `label` gets a
//    new instance id, from one above the largest id in use.
// Edits give their faces class `label`; a face of a countable class gets `instance` (0: none),
// any other face instance 0.
//
// JSON form (annotation scripts' "mesh" list, docs/annotation.md): {"op": "lasso-faces" |
// "brush-faces" | "box-faces" | "fill-faces" | "plane-faces" | "instances-faces" | "undo" |
// "redo", "frame": F (lasso, brush: whose camera), "points": [[x, y], ...], "radius",
// "through", "min": [x, y, z], "max": [x, y, z], "face", "angle_deg", "distance", "label",
// "instance"}.

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/label_set.h"
#include "core/mesh.h"
#include "core/pose.h"

namespace semap {

/// Face adjacency through shared edges (an edge shared by more than two faces links them
/// all), and the faces' centroids and unit normals; built once per mesh.
class MeshTopology {
 public:
  explicit MeshTopology(const TriangleMesh& mesh);
  size_t num_faces() const { return centroids_.size(); }
  /// The faces sharing an edge with face f.
  std::pair<const int*, const int*> Neighbours(int f) const {
    return {neighbours_.data() + offsets_[f], neighbours_.data() + offsets_[f + 1]};
  }
  const Eigen::Vector3f& centroid(int f) const { return centroids_[f]; }
  /// Zero for a degenerate face.
  const Eigen::Vector3f& normal(int f) const { return normals_[f]; }
  size_t bytes() const;

 private:
  std::vector<std::int64_t> offsets_;
  std::vector<int> neighbours_;
  std::vector<Eigen::Vector3f> centroids_, normals_;
};

/// The labels of a mesh being annotated, one per face.
struct MeshAnnotation {
  std::vector<uint8_t> labels;      ///< class ids; the label set's void where unlabelled
  std::vector<uint32_t> instances;  ///< instance ids of countable classes; 0 = none
};

/// Changed faces with their labels and instances before and after, ascending face order.
struct FacePatch {
  std::vector<int> faces;
  std::vector<uint8_t> label_before, label_after;
  std::vector<uint32_t> instance_before, instance_after;

  bool empty() const { return faces.empty(); }
  void Apply(MeshAnnotation& annotation) const;
  void Revert(MeshAnnotation& annotation) const;
  size_t bytes() const;
  /// `a` then `b` as one patch (faces of both; before from the first to touch a face, after
  /// from the last).
  static FacePatch Merge(const FacePatch& a, const FacePatch& b);
};

/// A camera looking at the mesh, with the face each of its pixels sees.
struct MeshView {
  PinholeCamera camera;
  Pose cam_from_world;
  cv::Mat face_ids;  ///< CV_32SC1 of the camera's size, -1 where no face is drawn
  cv::Mat depth;     ///< CV_32FC1 of the same size (+inf where none), or empty
  /// Per face, faces the view hides (hidden classes: not drawn, so not in face_ids either),
  /// which lasso and brush never take, through or not; empty: none.
  std::vector<char> hidden;
};

struct MeshOp {
  enum class Kind { kLasso, kBrush, kBox, kFill, kPlane, kInstances, kUndo, kRedo };
  Kind kind = Kind::kFill;
  int frame = -1;                   ///< lasso, brush in scripts: the frame whose camera is used
  std::vector<cv::Point2d> points;  ///< lasso polygon, brush stroke: pixels of the view
  double radius = 10;               ///< brush: pixels
  bool through = false;             ///< lasso, brush: hidden faces too
  Eigen::Vector3d min = Eigen::Vector3d::Zero(), max = Eigen::Vector3d::Zero();  ///< box
  int face = -1;          ///< fill, plane: the seed face
  double angle_deg = 10;  ///< plane: normal tolerance
  double distance = 0.1;  ///< plane: distance from the seed's plane, metres
  int label = 0;
  int instance = 0;  ///< given to faces of countable classes (0: none)

  bool is_history() const { return kind == Kind::kUndo || kind == Kind::kRedo; }
  /// The seed of a fill or plane op is picked in a view (no face index given).
  bool picks_seed() const {
    return (kind == Kind::kFill || kind == Kind::kPlane) && face < 0 && points.size() == 1;
  }
  bool needs_view() const { return kind == Kind::kLasso || kind == Kind::kBrush || picks_seed(); }
  nlohmann::json ToJson() const;
  /// Throws semap::Error naming `where` for an unknown op or key or a malformed field.
  static MeshOp FromJson(const nlohmann::json& j, const std::string& where);
  /// Throws semap::Error naming `where` when the label is not a class (or the void), the seed
  /// face is not one of `num_faces`, the box is inverted, a tolerance or the radius is out of
  /// range, or a lasso has fewer than three points.
  void Check(size_t num_faces, const LabelSet& labels, const std::string& where) const;
};
const char* MeshOpName(MeshOp::Kind kind);

/// The face `view` sees at `pixel`, else the nearest one it sees within `radius` pixels (a
/// fused mesh has many small holes); -1 when none.
int FaceNear(const MeshView& view, cv::Point2d pixel, int radius = 4);

/// The faces `op` selects (before the label test of an edit; for previews), ascending.
/// `view` is needed by lasso and brush (else semap::Error).
std::vector<int> OpFaces(const MeshTopology& topology, const MeshAnnotation& annotation,
                         const MeshOp& op, const MeshView* view);

/// The patch `op` makes on `annotation` (not applied). Undo and redo give an empty patch.
FacePatch ComputeMeshEdit(const MeshTopology& topology, const MeshAnnotation& annotation,
                          const MeshOp& op, const LabelSet& labels, const MeshView* view);

}  // namespace semap
