#pragma once
// The labelled 3D model of a whole dataset (METHODS.md sections 6 and 7): the fused mesh, the
// per-frame labels (the labels stage's index images and class scores, or the dataset's ground
// truth), poses; accumulated frame by frame into face votes and vertex scores, labelled by vote
// or the mesh CRF, written as <out>/labelled_mesh.ply (semantic3d/labelled_mesh_io.h) and scored
// against the dataset's ground truth when it has some.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/label_set.h"
#include "core/pose.h"
#include "core/progress.h"
#include "eval/label_metrics.h"
#include "io/class_scores.h"
#include "io/dataset.h"
#include "io/frame_labels.h"
#include "semantic3d/mesh_labelling.h"

namespace semap {

/// Pose of the left camera that took the labelled image of a frame: cam_from_world.
Pose LeftCamFromWorld(const Dataset& dataset, const Pose& world_from_ref);

/// Face votes and vertex scores of `frames`, in parallel over frames. Throws what
/// LoadFrameLabels throws; semap::Cancelled on cancel.
MeshLabelAccumulator AccumulateFrames(const Dataset& dataset,
                                      const std::vector<Pose>& world_from_ref,
                                      const TriangleMesh& mesh, const FrameLabelSource& source,
                                      const std::vector<int>& frames, double max_depth_m,
                                      const LabelSet& labels, Progress& progress);

struct LabelEvaluation {
  /// Pixels with ground truth on which the mesh projects; every score below is over those,
  /// so image and mesh labellings are compared on the same pixels.
  ConfusionMatrix image;                ///< the source's own per-frame labels
  std::vector<ConfusionMatrix> meshes;  ///< one per face labelling, reprojected
  int64_t gt_pixels = 0;                ///< all non-void ground-truth pixels
  int64_t covered_pixels = 0;           ///< of those, where the mesh projects
};

/// Renders `mesh` into every frame of `frames` and scores each labelling of its faces (and the
/// source's labels) against the dataset's ground-truth labels.
LabelEvaluation EvaluateReprojection(
    const Dataset& dataset, const std::vector<Pose>& world_from_ref, const TriangleMesh& mesh,
    const std::vector<std::vector<uint8_t>>& face_labellings, const FrameLabelSource& source,
    const std::vector<int>& frames, double max_depth_m, const LabelSet& labels, Progress& progress);

/// Geometric label accuracy: every face of `mesh` whose centroid lies within `threshold_m` of
/// a face of `reference` (the synthetic world) is compared with the label of the nearest such
/// face; one count per face. Faces farther away are left out (`matched` says how many were in).
struct GeometricLabelAccuracy {
  ConfusionMatrix confusion;
  int64_t matched_faces = 0;
  int64_t faces = 0;
  std::vector<uint8_t> right;  ///< per face: 1 right, 0 wrong, 255 not matched (or void truth)
};
GeometricLabelAccuracy EvaluateFaceLabels(const TriangleMesh& mesh,
                                          const std::vector<uint8_t>& face_labels,
                                          const TriangleMesh& reference, double threshold_m,
                                          const LabelSet& labels);

struct Semantic3dOptions {
  MeshLabellingOptions labelling;
  int frame_stride = 1;  ///< every n-th frame is labelled into the mesh, >= 1
  int first_frame = 0;
  int end_frame = -1;     ///< one past the last; -1 = to the end
  std::vector<int> skip;  ///< frames to leave out
  /// "" = the dataset's ground-truth label set.
  std::string label_set;
  /// Score against the dataset's ground truth (every eval_stride-th frame) when it has some.
  bool evaluate = true;
  int eval_stride = 2;
  double geometric_threshold_m = 0.3;  ///< for EvaluateFaceLabels, > 0

  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
  /// The options (not the wiring: skip).
  nlohmann::json ToJson() const { return json::Write(*this); }
  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("labelling", self.labelling);
    v("frame_stride", self.frame_stride);
    v("first_frame", self.first_frame);
    v("end_frame", self.end_frame);
    v("label_set", self.label_set);
    v("evaluate", self.evaluate);
    v("eval_stride", self.eval_stride);
    v("geometric_threshold_m", self.geometric_threshold_m);
  }
};

struct Semantic3dSummary {
  int frames = 0;
  size_t faces = 0;
  size_t vertices = 0;
  int64_t registered_pixels = 0;
  int64_t unseen_faces = 0;
  double accumulate_s = 0;  ///< rendering and registering every frame's pixels
  double label_s = 0;       ///< vote or mesh CRF
  nlohmann::json crf;
  nlohmann::json evaluation;
  std::vector<std::string> outputs;
  nlohmann::json ToJson() const;
};

/// Labels the mesh at `mesh_path` into <out_dir>/labelled_mesh.ply. `world_from_ref`: one pose
/// of the reference camera per frame. Throws semap::Error for bad options, a wrong pose count,
/// a missing or unreadable mesh or labels, an unwritable `out_dir`; semap::Cancelled on cancel.
Semantic3dSummary LabelMeshSequence(const Dataset& dataset, const std::vector<Pose>& world_from_ref,
                                    const std::filesystem::path& mesh_path,
                                    const FrameLabelSource& source,
                                    const Semantic3dOptions& options,
                                    const std::filesystem::path& out_dir, Progress& progress);

/// The label set of a run: `name`, or the dataset's ground-truth set when `name` is empty.
/// Throws semap::Error when neither is known.
LabelSet ResolveLabelSet(const Dataset& dataset, const std::string& name);

}  // namespace semap
