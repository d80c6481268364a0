#pragma once
// A truncated signed distance field in sparse, hashed voxel blocks (METHODS.md section 3).
//
// Voxel (i, j, k) is the sample point (i, j, k) * voxel_m in the world frame; block (a, b, c)
// holds the voxels [8a, 8a + 8) x [8b, 8b + 8) x [8c, 8c + 8). The stored distance is
// normalised by the truncation distance: +1 in free space in front of a surface, 0 on it,
// negative behind it (down to -1).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>
#include <unordered_map>
#include <vector>

#include "core/camera.h"
#include "core/pose.h"
#include "io/json_fields.h"

namespace semap {

inline constexpr int kBlockSide = 8;
inline constexpr int kBlockVoxels = kBlockSide * kBlockSide * kBlockSide;

struct TsdfOptions {
  enum class Weighting {
    kConstant,       ///< every observation counts 1
    kInverseSquare,  ///< min(1, (1 m / z)^2): stereo depth error grows with z^2
    /// min(1, (sigma_ref / sigma)^2) from each pixel's depth sigma (the depth stage's
    /// %06d.sigma.pfm), the inverse variance; the truncation behind the surface grows to
    /// sigma_truncation * sigma where that exceeds the fixed one. Depth without a sigma map
    /// (ground truth) counts as exact: weight 1, the fixed truncation.
    kSigma,
  };
  double voxel_m = 0.1;          ///< voxel side, metres, in [0.005, 1]
  double truncation_voxels = 6;  ///< truncation distance in voxels, in [1, 32]
  /// Depths beyond this are ignored, metres, > 0. Stereo depth error grows with z^2: on the
  /// synthetic street SGBM meshes are 94 % accurate at 12 m, 72 % at 20 m (docs/results.md).
  double max_depth_m = 12;
  Weighting weighting = Weighting::kConstant;
  double sigma_ref_m = 0.05;    ///< kSigma: depth sigma of weight 1, metres, > 0
  double sigma_truncation = 3;  ///< kSigma: truncation at least this many sigmas, >= 0
  double max_weight = 100;      ///< cap of the accumulated weight (adapts to change), > 0
  int pixel_stride = 4;         ///< every n-th pixel row/column allocates blocks, [1, 8]
  /// Per-class score slots per voxel for the semantic stages (0 = none); fusion allocates,
  /// keeps and stores them but does not fill them. At most 64.
  int label_classes = 0;

  double block_m() const { return voxel_m * kBlockSide; }
  double truncation_m() const { return voxel_m * truncation_voxels; }
  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
  nlohmann::json ToJson() const { return json::Write(*this); }
  static constexpr json::Names kWeightingNames{
      std::to_array<json::Named<Weighting>>({{Weighting::kConstant, "constant"},
                                             {Weighting::kInverseSquare, "inverse-square"},
                                             {Weighting::kSigma, "sigma"}})};
  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("voxel_m", self.voxel_m);
    v("truncation_voxels", self.truncation_voxels);
    v("max_depth_m", self.max_depth_m);
    v("weighting", self.weighting, kWeightingNames);
    v("sigma_ref_m", self.sigma_ref_m);
    v("sigma_truncation", self.sigma_truncation);
    v("max_weight", self.max_weight);
    v("pixel_stride", self.pixel_stride);
    v("label_classes", self.label_classes);
  }
};

struct Voxel {
  float tsdf = 1;    ///< signed distance / truncation distance, in [-1, 1]
  float weight = 0;  ///< 0 = never observed
  std::array<uint8_t, 3> rgb{};
  uint8_t reserved = 0;
};
static_assert(sizeof(Voxel) == 12);

struct VoxelBlock {
  std::array<Voxel, kBlockVoxels> voxels;  ///< index x + 8 (y + 8 z)
  /// Empty, or kBlockVoxels * label_classes scores (voxel-major: voxel v's scores start at
  /// v * label_classes), quantised to 0..65535 by the stage that fills them.
  std::vector<uint16_t> label_scores;

  static int Index(int x, int y, int z) { return x + kBlockSide * (y + kBlockSide * z); }
  bool operator==(const VoxelBlock& other) const;
};

using BlockKey = Eigen::Vector3i;

/// Block coordinates packed into 64 bits (21 bits each, two's complement).
uint64_t PackBlockKey(const BlockKey& key);
BlockKey UnpackBlockKey(uint64_t packed);

struct IntegrationStats {
  int64_t valid_pixels = 0;  ///< finite depth in (0, max_depth]
  int64_t blocks = 0;        ///< blocks updated
  int64_t new_blocks = 0;    ///< of those, allocated by this frame
};

class TsdfVolume {
 public:
  using Blocks = std::unordered_map<uint64_t, std::unique_ptr<VoxelBlock>>;

  /// Throws semap::Error on bad options.
  explicit TsdfVolume(TsdfOptions options);

  const TsdfOptions& options() const { return options_; }

  /// Fuses one depth map (CV_32FC1 metres along the optical axis; NaN, inf, <= 0 and beyond
  /// max_depth are ignored) seen by `camera` at `world_from_cam`. `color` is empty, CV_8UC1 or
  /// CV_8UC3 (BGR) of the same size. Blocks are allocated around the observed surfaces only
  /// where `allow` (when given) returns true. `sigma_m` (CV_32FC1 metres, the depth's standard
  /// deviation per pixel) is used by Weighting::kSigma and ignored otherwise; without it the
  /// depth counts as exact (weight 1, the fixed truncation), as ground truth is. Parallel over
  /// blocks. Throws semap::Error when the images do not match the camera.
  IntegrationStats Integrate(const cv::Mat& depth_m, const cv::Mat& color,
                             const PinholeCamera& camera, const Pose& world_from_cam,
                             const std::function<bool(const BlockKey&)>& allow = {},
                             const cv::Mat& sigma_m = {});

  const VoxelBlock* Find(const BlockKey& key) const;
  size_t num_blocks() const { return blocks_.size(); }
  const Blocks& blocks() const { return blocks_; }
  std::vector<BlockKey> Keys() const;
  /// Adds another volume's observations (of the same voxel size and label classes): where both
  /// observed a voxel, the weighted mean of their distances and colours, the weights summed and
  /// capped at max_weight; label scores summed (saturating). Volumes fused from disjoint sets of
  /// frames add up to the volume of all of them while no voxel reaches max_weight.
  void Add(const TsdfVolume& other);
  /// Adds a block, replacing any block at `key`.
  void Insert(const BlockKey& key, std::unique_ptr<VoxelBlock> block);
  /// Moves the blocks for which `take` returns true into a new volume.
  TsdfVolume Take(const std::function<bool(const BlockKey&)>& take);
  /// A new unobserved block (label score slots allocated when label_classes > 0).
  std::unique_ptr<VoxelBlock> NewBlock() const;

 private:
  std::vector<BlockKey> TouchedBlocks(const cv::Mat& depth_m, const PinholeCamera& camera,
                                      const Pose& world_from_cam, int64_t* valid_pixels) const;

  TsdfOptions options_;
  Blocks blocks_;
};

/// Volumes searched in order for a block, e.g. a tile and its neighbours.
class BlockSource {
 public:
  explicit BlockSource(std::vector<const TsdfVolume*> volumes) : volumes_(std::move(volumes)) {}
  const VoxelBlock* Find(const BlockKey& key) const;

 private:
  std::vector<const TsdfVolume*> volumes_;
};

}  // namespace semap
