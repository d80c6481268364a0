#pragma once
// The 21-D superpixel observation of Table 1 of "Recursive Inference for Prediction of Objects
// in Urban Environments" (METHODS.md section 9), computed in one pass over (a stride of) the
// pixels. Layout (kFeature* indices):
//   image (13): Lab mean (3), Lab std (3), RGB mean (3), RGB std (3), vertical position v/height;
//   3D (8): centroid [depth z, height -y, |lateral x|] in the camera frame (metres); mean and std
//   of |d_s - d_j| over the image neighbours j when the superpixel is in front of them (d_s below
//   their mean depth), else the default 0, 0; neighbouring planarity 1 - mean_j |n_s . n_j|;
//   superpixel planarity 3 s3 / (s1 + s2 + s3) (singular values of the centred points); vertical
//   orientation |n_s . k| with k the camera's vertical axis.
// Defaults (0) apply where depth is missing: planarity and orientation for fewer than 3 points,
// the neighbour terms without neighbours that have 3D points. Superpixels without any 3D point
// are not nodes: the method labels only where there is 3D (the paper's "effective" region).

#include <Eigen/Core>
#include <array>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "core/camera.h"
#include "segmentation/superpixels.h"

namespace semap {

inline constexpr int kFeatureDims = 21;
inline constexpr int kImageFeatureDims = 13;
inline constexpr int kFeatureLabMean = 0, kFeatureLabStd = 3, kFeatureRgbMean = 6,
                     kFeatureRgbStd = 9, kFeatureRow = 12, kFeatureCentroid = 13,
                     kFeatureInFront = 16, kFeatureNeighbourPlanarity = 18, kFeaturePlanarity = 19,
                     kFeatureVertical = 20;

using FeatureVector = std::array<float, kFeatureDims>;

struct NodeFeatureOptions {
  int stride = 2;          ///< every N-th pixel row and column is sampled, [1, 8]
  float max_depth_m = 30;  ///< depth beyond this is missing (the paper's 30 m range)
  int min_points = 3;      ///< 3D samples a superpixel needs to become a node, >= 1
  void Check() const;
  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("stride", self.stride);
    v("max_depth_m", self.max_depth_m);
    v("min_points", self.min_points);
  }
};

/// The superpixels of one frame that have 3D points: the CRF nodes.
struct FrameNodes {
  std::vector<FeatureVector> features;
  std::vector<Eigen::Vector3f> centroid;  ///< camera frame, metres
  std::vector<Eigen::Vector3f> lab_mean;  ///< L in [0, 100], a and b in about [-128, 127]
  std::vector<int> superpixel;            ///< superpixel id of each node
  std::vector<int> node_of_superpixel;    ///< -1 for superpixels without 3D points
  int size() const { return static_cast<int>(features.size()); }
};

/// Features of every superpixel with at least min_points valid depth samples. `depth` is
/// CV_32FC1 metres along the optical axis (0, negative or non-finite = missing) of the image's
/// size. Throws semap::Error on size or type mismatches.
FrameNodes ComputeFrameNodes(const cv::Mat& bgr, const cv::Mat& depth, const PinholeCamera& camera,
                             const Superpixels& superpixels, const NodeFeatureOptions& options);

}  // namespace semap
