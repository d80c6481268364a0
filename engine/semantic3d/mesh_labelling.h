#pragma once
// Labels of mesh faces and vertices from labelled images (METHODS.md sections 6 and 7).
//
// Registration. A frame's face buffer (semantic3d/face_buffer.h) says which face every pixel
// sees, so a pixel is registered to exactly the surface point it images: occluded faces get
// nothing and no sampling is needed (sampling points per face, the published method,
// approximates this with a density unrelated to the image's). For the vertex CRF a pixel is
// registered to the vertex of its face with the largest barycentric weight, i.e. the nearest
// vertex, so every pixel counts once.
//
// Vote: a face takes the majority label of its pixels (histogram kept: confidence = share of
// the votes for the winner). Mesh CRF: vertices are nodes, mesh edges Potts edges of weight
//   w_ij = potts_weight * exp(-d_ij^2 / (2 potts_sigma_m^2))   (d_ij the 3D edge length),
// unaries -log f_l with f the registered pixels' class scores combined by max, average, or an
// average weighted by 1 / (3D distance of the pixel's surface point from its camera centre).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/mesh.h"
#include "core/progress.h"
#include "crf/alpha_expansion.h"
#include "crf/energy.h"
#include "io/class_scores.h"
#include "io/json_fields.h"
#include "semantic3d/face_buffer.h"

namespace semap {

enum class MeshLabelMethod { kVote, kCrf };
enum class ScoreFusion { kMax, kAverage, kWeighted };

/// "vote" | "crf" and "max" | "average" | "weighted"; throw semap::Error for other names.
MeshLabelMethod ParseMeshLabelMethod(const std::string& name);
ScoreFusion ParseScoreFusion(const std::string& name);
std::string ToString(MeshLabelMethod method);
std::string ToString(ScoreFusion fusion);

struct MeshLabellingOptions {
  MeshLabelMethod method = MeshLabelMethod::kCrf;
  ScoreFusion fusion = ScoreFusion::kAverage;
  /// Pixels whose surface point lies deeper than this are not registered (far pixels are the
  /// least reliable), metres along the optical axis.
  double max_depth_m = 30;
  float potts_weight = 0.5F;      ///< >= 0; see the header comment
  float potts_sigma_m = 0.25F;    ///< > 0
  float min_probability = 1e-3F;  ///< scores are clamped here before the log, in (0, 1)
  crf::ExpansionOptions expansion;

  static constexpr json::Names kMethodNames{std::to_array<json::Named<MeshLabelMethod>>(
      {{MeshLabelMethod::kVote, "vote"}, {MeshLabelMethod::kCrf, "crf"}})};
  static constexpr json::Names kFusionNames{
      std::to_array<json::Named<ScoreFusion>>({{ScoreFusion::kMax, "max"},
                                               {ScoreFusion::kAverage, "average"},
                                               {ScoreFusion::kWeighted, "weighted"}})};

  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
  nlohmann::json ToJson() const { return json::Write(*this); }
  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("method", self.method, kMethodNames);
    v("fusion", self.fusion, kFusionNames);
    v("max_depth_m", self.max_depth_m);
    v("potts_weight", self.potts_weight);
    v("potts_sigma_m", self.potts_sigma_m);
    v("min_probability", self.min_probability);
    v("expansion", self.expansion);
  }
};

/// Per-face vote histograms and per-vertex fused class scores of a mesh, accumulated frame by
/// frame. One accumulator per thread; Merge() adds them up.
class MeshLabelAccumulator {
 public:
  MeshLabelAccumulator(const TriangleMesh& mesh, int num_labels);

  /// Adds one frame: `buffer` rendered with corners, `labels` CV_8UC1 (ids >= num_labels, e.g.
  /// void, do not vote), `scores` the class probabilities (nullptr: one-hot of `labels`).
  /// Throws semap::Error naming `source` when sizes or label counts disagree.
  void AddFrame(const FaceBuffer& buffer, const cv::Mat& labels, const ClassScores* scores,
                const PinholeCamera& camera, const std::string& source);
  void Merge(const MeshLabelAccumulator& other);

  int num_labels() const { return num_labels_; }
  size_t num_faces() const { return votes_.size() / num_labels_; }
  size_t num_vertices() const { return observations_.size(); }
  /// Votes of face f for label l.
  uint32_t votes(size_t f, int l) const { return votes_[f * num_labels_ + l]; }
  /// Registered pixels of vertex v.
  uint32_t observations(size_t v) const { return observations_[v]; }
  /// Fused score f_l of vertex v (0 when the vertex has no registered pixel).
  float FusedScore(size_t v, int l, ScoreFusion fusion) const;
  int64_t registered_pixels() const { return registered_pixels_; }
  /// Bytes held, for memory reports.
  size_t bytes() const;

 private:
  const TriangleMesh& mesh_;
  int num_labels_;
  std::vector<uint32_t> votes_;         ///< faces x labels
  std::vector<uint32_t> observations_;  ///< per vertex
  std::vector<float> max_;              ///< vertices x labels
  std::vector<float> sum_;              ///< vertices x labels
  std::vector<float> weighted_sum_;     ///< vertices x labels
  std::vector<float> weight_;           ///< per vertex: sum of 1 / distance
  int64_t registered_pixels_ = 0;
};

struct MeshLabelling {
  std::vector<uint8_t> face_labels;    ///< one per face; void_id where nothing was seen
  std::vector<uint8_t> vertex_labels;  ///< one per vertex; void_id where nothing was seen
  std::vector<float> face_confidence;  ///< share of the face's votes for its label (0: none)
  int64_t unseen_faces = 0;            ///< faces left void
  nlohmann::json crf;                  ///< energies and time of the mesh CRF, when it ran
};

/// Majority vote per face; a vertex takes the majority of its incident faces' votes.
MeshLabelling LabelByVote(const TriangleMesh& mesh, const MeshLabelAccumulator& acc,
                          uint8_t void_id);

/// The mesh CRF energy (see the header comment); vertices without registered pixels have zero
/// unaries, so the pairwise term labels them from their neighbours.
crf::Energy BuildMeshEnergy(const TriangleMesh& mesh, const MeshLabelAccumulator& acc,
                            const MeshLabellingOptions& options);

/// Alpha-expansion on BuildMeshEnergy from the unary argmin. Vertices of mesh components
/// without any registered pixel stay void; a face takes the majority of its vertex labels
/// (all three differ: the label of the vertex with most registered pixels).
MeshLabelling LabelByCrf(const TriangleMesh& mesh, const MeshLabelAccumulator& acc,
                         const MeshLabellingOptions& options, uint8_t void_id,
                         Progress& progress = NullProgress());

/// LabelByVote or LabelByCrf as options.method says.
MeshLabelling LabelMesh(const TriangleMesh& mesh, const MeshLabelAccumulator& acc,
                        const MeshLabellingOptions& options, uint8_t void_id,
                        Progress& progress = NullProgress());

/// The mesh rendered into a camera as a label image (CV_8UC1): the label of the face each
/// pixel sees, void_id where no face is drawn (nothing within buffer options' max depth).
cv::Mat ProjectFaceLabels(const TriangleMesh& mesh, const std::vector<uint8_t>& face_labels,
                          const PinholeCamera& camera, const Pose& cam_from_world,
                          const FaceBufferOptions& options, uint8_t void_id);

}  // namespace semap
