#pragma once
// Per-frame ground truth from a labelled 3D model: the mesh rendered into every frame's left
// camera with an exact z-buffer (semantic3d/face_buffer.h), so that labelling the model once
// labels every frame, occlusion included.
//
// For each frame, under the output folder:
//   labels/%06d.png     uint8 class index (void where nothing is known)
//   instances/%06d.png  uint16 instance id of the face seen (0 = none)
//   depth/%06d.pfm      float metres along the optical axis of the surface seen (0 = none)
//   color/%06d.png      the labels in the label set's colours (a preview)
// and export.json with the options, per-frame counts and, when the dataset has ground truth,
// the agreement with it.
//
// Rules, pixel by pixel:
//   - no face within max_depth_m: void (instance 0, depth 0);
//   - a hole in the mesh gives void, never the surface behind it: closed boundary loops of the
//     mesh up to hole_max_edges edges are covered by void patches before rendering (the outer
//     border of a fused mesh is one long loop and stays open);
//   - with depth_check_m > 0, a pixel whose rendered depth differs from the frame's own depth
//     map (where it has one) by more than that is void;
//   - the frame's 2D hand labels override the projection wherever they are not void (their
//     instances with them); they stay in the project's annotations, so they survive re-export.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <vector>

#include "core/label_set.h"
#include "core/mesh.h"
#include "core/pose.h"
#include "core/progress.h"
#include "io/dataset.h"

namespace semap {

/// The export folder of the layout above.
class GtExportLayout {
 public:
  explicit GtExportLayout(std::filesystem::path root) : root_(std::move(root)) {}
  static constexpr const char* kFolders[] = {"labels", "instances", "depth", "color"};
  const std::filesystem::path& root() const { return root_; }
  std::filesystem::path Labels(int frame) const { return File(0, frame, ".png"); }
  std::filesystem::path Instances(int frame) const { return File(1, frame, ".png"); }
  std::filesystem::path Depth(int frame) const { return File(2, frame, ".pfm"); }
  std::filesystem::path Color(int frame) const { return File(3, frame, ".png"); }
  std::filesystem::path Summary() const { return root_ / "export.json"; }

 private:
  std::filesystem::path File(int folder, int frame, const char* extension) const;
  std::filesystem::path root_;
};

struct GtExportOptions {
  double max_depth_m = 30;   ///< surfaces deeper than this are not drawn, metres
  double depth_check_m = 0;  ///< > 0: void where the rendered and the frame's depth differ more
  int hole_max_edges = 200;  ///< boundary loops up to this many edges are holes (0: none)

  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("max_depth_m", self.max_depth_m);
    v("depth_check_m", self.depth_check_m);
    v("hole_max_edges", self.hole_max_edges);
  }
  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
};

/// 2D hand labels of one frame that override the projection.
struct GtOverride {
  cv::Mat labels;     ///< CV_8UC1; void where the projection stays
  cv::Mat instances;  ///< CV_16UC1, or empty
};

/// What the export reads per frame besides the mesh; called from several threads at once.
struct GtExportInputs {
  /// The frame's own depth (CV_32FC1 metres, 0 = unknown) for the depth check; empty: none.
  std::function<cv::Mat(int frame)> depth;
  /// The frame's hand labels, nullopt when it has none.
  std::function<std::optional<GtOverride>(int frame)> override_labels;
};

struct GtExportFrame {
  int frame = 0;
  int64_t labelled = 0;      ///< pixels with a class
  int64_t no_surface = 0;    ///< void: nothing within range, or a hole
  int64_t depth_failed = 0;  ///< void: the depth check
  int64_t overridden = 0;    ///< pixels taken from the hand labels
  double agreement = -1;     ///< with the dataset's ground truth where both label (-1: none)
  double coverage = -1;      ///< share of the ground truth's labelled pixels labelled (-1: none)
};

struct GtExportSummary {
  std::vector<GtExportFrame> frames;
  int holes_covered = 0;   ///< boundary loops covered by void patches
  int64_t hole_faces = 0;  ///< faces of those patches
  double seconds = 0;
  nlohmann::json evaluation;  ///< against the dataset's ground truth, when it has some
  nlohmann::json ToJson() const;
};

/// The void patches covering the holes of `mesh`: triangles over every closed boundary loop of
/// at most max_edges edges (vertex indices into `mesh`), and the number of loops covered.
std::vector<Eigen::Vector3i> HolePatches(const TriangleMesh& mesh, int max_edges, int* loops);

/// Exports `frames` of `dataset` from `mesh` (face_labels required, face_instances optional)
/// into `out_dir` (layout above), `world_from_ref` one pose per dataset frame. Throws
/// semap::Error for bad options, a wrong pose count, inputs of the wrong size, an instance id
/// above 65535 or an unwritable folder; semap::Cancelled on cancel.
GtExportSummary ExportGroundTruth(const Dataset& dataset, const std::vector<Pose>& world_from_ref,
                                  const TriangleMesh& mesh, const std::vector<int>& frames,
                                  const GtExportOptions& options, const LabelSet& labels,
                                  const GtExportInputs& inputs,
                                  const std::filesystem::path& out_dir, Progress& progress);

}  // namespace semap
