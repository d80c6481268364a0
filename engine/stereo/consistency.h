#pragma once
// Multi-view consistency of depth maps: a pixel's depth is kept only when the depth maps of
// neighbouring frames, seen through the camera poses, agree with it within its uncertainty.
//
//   For pixel p of the centre frame with depth z and sigma s, its point X = z K^-1 p goes into
//   each neighbour j (X_j = T_j^-1 T_c X), which is read at the nearest pixel q of K X_j.
//   Where neighbour j has a depth z_j(q) with sigma s_j(q), it tests p:
//     agrees   when |z_j(q) - X_j.z| <= agree_sigma * sqrt(s^2 + s_j(q)^2);
//     disagrees otherwise: either j sees through X (z_j(q) > X_j.z, X floats in free space) or
//     something nearer hides X from j (z_j(q) < X_j.z; an outlier behind the true surface, or
//     a real point occluded in j).
//   The pixel stays when at least min(min_agree, tested) neighbours agree, tested being the
//   neighbours that have a depth at q (a pixel no neighbour tests is kept: no evidence against
//   it). With `average`, a kept pixel's depth becomes the inverse-variance mean of its own
//   depth and of the agreeing neighbours' points' depths in the centre frame, and its sigma
//   1 / sqrt(sum of weights).
//   Chosen on a development street (synthetic seed 7): docs/results.md, "Multi-view
//   consistency".

#include <opencv2/core/mat.hpp>
#include <span>

#include "core/camera.h"
#include "core/pose.h"

namespace semap {

struct DepthConsistencyOptions {
  int neighbours = 0;        ///< frames on either side that test each depth map (0 = off)
  double agree_sigma = 2.0;  ///< agreement tolerance in combined sigmas
  int min_agree = 1;         ///< neighbours that must agree with a depth for it to stay
  bool average = true;       ///< average the agreeing depths (else keep the frame's own)

  bool enabled() const { return neighbours > 0; }
  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("neighbours", self.neighbours);
    v("agree_sigma", self.agree_sigma);
    v("min_agree", self.min_agree);
    v("average", self.average);
  }
};

/// A depth map (CV_32FC1 metres, 0 = none), its sigma (CV_32FC1 metres) and its camera pose.
struct PosedDepth {
  cv::Mat depth;
  cv::Mat sigma;
  Pose world_from_cam = Pose::Identity();
};

struct ConsistentDepth {
  cv::Mat depth;        ///< CV_32FC1, 0 where dropped
  cv::Mat sigma;        ///< CV_32FC1
  int64_t tested = 0;   ///< pixels with a depth that at least one neighbour tested
  int64_t dropped = 0;  ///< pixels with a depth that were dropped
};

/// The centre's depth map tested against its neighbours' (same camera, same size). Throws
/// semap::Error on mismatched sizes or types.
ConsistentDepth MakeDepthConsistent(const PosedDepth& centre,
                                    std::span<const PosedDepth> neighbours,
                                    const PinholeCamera& camera,
                                    const DepthConsistencyOptions& options);

}  // namespace semap
