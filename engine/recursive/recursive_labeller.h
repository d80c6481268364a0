#pragma once
// The online recursive labeller (METHODS.md section 9): per frame SLIC superpixels, the 21-D
// features, k-NN unaries (eq. 4), a Euclidean MST over the superpixels' 3D centroids with Potts
// edges from colour and 3D distance, and exact tree belief propagation (crf/tree_bp.h). In
// recursive mode the previous frame's nodes, moved into the current camera by the poses, join
// the MST as evidence: their unaries are -log of their marginals from the previous frame and
// the MST edges between two of them are dropped, so the graph is a forest and the marginals
// are p(x^k | x^{k-1}, z^k). Without a pose, after a lost frame or on a pose jump the frame
// falls back to single-frame inference p(x^k | z^k).

#include <optional>
#include <vector>

#include "core/camera.h"
#include "core/pose.h"
#include "io/json_fields.h"
#include "recursive/features.h"
#include "recursive/knn_model.h"
#include "segmentation/superpixels.h"

namespace semap {

struct RecursiveOptions {
  SuperpixelOptions superpixels;
  NodeFeatureOptions features;
  bool recursive = true;  ///< false: every frame on its own
  /// A larger motion between consecutive frames is an odometry failure: single-frame fallback.
  double max_jump_m = 5.0;
  double max_jump_deg = 20.0;
  /// Floor of an evidence node's previous marginal, so that one confident old node cannot veto
  /// the current frame's data: its unary is at most -log(evidence_floor).
  float evidence_floor = 0.02F;
  /// nanoflann's eps for the k-NN unary (KnnClassifier): each neighbour's squared distance is
  /// within a factor 1 + eps of the exact one; 0 = exact. Chosen on a development street (seed 7,
  /// model of seed 11), where eps 4 cut the k-NN from 17.1 to 4.4 ms per frame and changed global
  /// accuracy by +0.2 points (docs/results.md).
  float knn_approximation = 4.0F;
  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
  nlohmann::json ToJson() const { return json::Write(*this); }
  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("superpixels", self.superpixels);
    v("features", self.features);
    v("recursive", self.recursive);
    v("max_jump_m", self.max_jump_m);
    v("max_jump_deg", self.max_jump_deg);
    v("evidence_floor", self.evidence_floor);
    v("knn_approximation", self.knn_approximation);
  }
};

/// Milliseconds per stage of one frame.
struct RecursiveTimings {
  double superpixels = 0, features = 0, knn = 0, mst = 0, bp = 0;
  double total() const { return superpixels + features + knn + mst + bp; }
};

struct FrameLabelling {
  Superpixels superpixels;
  FrameNodes nodes;
  std::vector<float> unary_posterior;  ///< k-NN eq. (4), node-major
  std::vector<float> marginals;        ///< sum-product, node-major
  std::vector<std::uint8_t> labels;    ///< max-product (MAP)
  bool used_previous = false;          ///< recursive inference (else single frame)
  int evidence_nodes = 0;              ///< previous nodes joined to the current tree
  RecursiveTimings ms;

  /// Per-pixel MAP labels (CV_8UC1); superpixels without 3D get `void_id`.
  cv::Mat LabelImage(std::uint8_t void_id) const;
  /// Per-pixel marginals, pixel-major (width x height x num_labels); zero without 3D.
  std::vector<float> PixelMarginals(int num_labels) const;
};

class RecursiveLabeller {
 public:
  /// Keeps a reference to `model`. Throws semap::Error for bad options or an unusable model.
  RecursiveLabeller(const RecursiveModel& model, RecursiveOptions options);

  /// Labels one frame. `depth` is CV_32FC1 metres (0 = missing); `world_from_cam` the frame's
  /// pose, nullopt when the odometry lost it (then the frame is labelled alone and starts a new
  /// recursion). Throws semap::Error on image/depth mismatches.
  FrameLabelling Label(const cv::Mat& bgr, const cv::Mat& depth, const PinholeCamera& camera,
                       const std::optional<Pose>& world_from_cam);
  /// The same frame inferred on its own, from a labelling's nodes and unaries (for comparisons
  /// of single-frame against recursive inference on identical superpixels).
  FrameLabelling SingleFrame(const FrameLabelling& labelling) const;

  /// Forgets the previous frame.
  void Reset() { previous_.reset(); }

 private:
  struct Previous {
    Pose world_from_cam;
    std::vector<Eigen::Vector3f> centroid_world;
    std::vector<Eigen::Vector3f> lab_mean;
    std::vector<float> marginals;
  };
  void Infer(FrameLabelling& out, const Previous* previous, const Pose* world_from_cam) const;

  const RecursiveModel& model_;
  RecursiveOptions options_;
  KnnClassifier knn_;
  std::optional<Previous> previous_;
};

}  // namespace semap
