#include "fusion/tsdf_volume.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/error.h"

namespace semap {
namespace {

// Adds an observation of weight w to a voxel: the weighted mean of distances and colours, the
// weight capped at max_weight (so the voxel keeps adapting).
void Blend(Voxel& cell, float tsdf, const std::array<uint8_t, 3>& rgb, float w, float max_weight) {
  const float total = cell.weight + w;
  cell.tsdf = (cell.tsdf * cell.weight + tsdf * w) / total;
  for (int c = 0; c < 3; ++c) {
    cell.rgb[c] = static_cast<uint8_t>((cell.rgb[c] * cell.weight + rgb[c] * w) / total + 0.5f);
  }
  cell.weight = std::min(total, max_weight);
}

constexpr int kKeyBits = 21;
constexpr uint64_t kKeyMask = (uint64_t{1} << kKeyBits) - 1;

int SignExtend(uint64_t bits) {
  const auto v = static_cast<int64_t>(bits << (64 - kKeyBits)) >> (64 - kKeyBits);
  return static_cast<int>(v);
}

bool ValidDepth(float d, float max_depth) { return d > 0 && d <= max_depth; }  // false for NaN

}  // namespace

void TsdfOptions::Check() const {
  auto fail = [](const std::string& m) { throw Error("fusion options: " + m); };
  if (!(voxel_m >= 0.005 && voxel_m <= 1)) fail("voxel size must be in [0.005, 1] m");
  if (!(truncation_voxels >= 1 && truncation_voxels <= 32)) {
    fail("truncation must be in [1, 32] voxels");
  }
  if (!(max_depth_m > 0 && std::isfinite(max_depth_m))) fail("maximum depth must be > 0 m");
  if (!(max_weight > 0)) fail("maximum weight must be > 0");
  if (pixel_stride < 1 || pixel_stride > 8) fail("pixel stride must be in [1, 8]");
  if (label_classes < 0 || label_classes > 64) fail("label classes must be in [0, 64]");
  if (!(sigma_ref_m > 0) || !(sigma_truncation >= 0)) {
    fail("sigma reference must be > 0 m and sigma truncation >= 0");
  }
}

bool VoxelBlock::operator==(const VoxelBlock& other) const {
  return std::memcmp(voxels.data(), other.voxels.data(), sizeof(voxels)) == 0 &&
         label_scores == other.label_scores;
}

uint64_t PackBlockKey(const BlockKey& key) {
  return (static_cast<uint64_t>(key.x()) & kKeyMask) |
         ((static_cast<uint64_t>(key.y()) & kKeyMask) << kKeyBits) |
         ((static_cast<uint64_t>(key.z()) & kKeyMask) << (2 * kKeyBits));
}

BlockKey UnpackBlockKey(uint64_t packed) {
  return {SignExtend(packed & kKeyMask), SignExtend((packed >> kKeyBits) & kKeyMask),
          SignExtend((packed >> (2 * kKeyBits)) & kKeyMask)};
}

TsdfVolume::TsdfVolume(TsdfOptions options) : options_(options) { options_.Check(); }

const VoxelBlock* TsdfVolume::Find(const BlockKey& key) const {
  const auto it = blocks_.find(PackBlockKey(key));
  return it == blocks_.end() ? nullptr : it->second.get();
}

std::vector<BlockKey> TsdfVolume::Keys() const {
  std::vector<uint64_t> packed;
  packed.reserve(blocks_.size());
  for (const auto& entry : blocks_) packed.push_back(entry.first);
  std::sort(packed.begin(), packed.end());  // a stable order for outputs
  std::vector<BlockKey> keys;
  keys.reserve(packed.size());
  for (uint64_t p : packed) keys.push_back(UnpackBlockKey(p));
  return keys;
}

void TsdfVolume::Add(const TsdfVolume& other) {
  SEMAP_CHECK(other.options_.voxel_m == options_.voxel_m &&
              other.options_.label_classes == options_.label_classes)
      << "adding TSDF volumes of other voxels";
  const float max_weight = static_cast<float>(options_.max_weight);
  for (const auto& [packed, from] : other.blocks_) {
    auto& to = blocks_[packed];
    if (!to) {
      to = std::make_unique<VoxelBlock>(*from);
      continue;
    }
    for (int v = 0; v < kBlockVoxels; ++v) {
      const Voxel& add = from->voxels[v];
      if (add.weight > 0) Blend(to->voxels[v], add.tsdf, add.rgb, add.weight, max_weight);
    }
    for (std::size_t i = 0; i < from->label_scores.size() && i < to->label_scores.size(); ++i) {
      to->label_scores[i] = static_cast<uint16_t>(
          std::min<int>(65535, int{to->label_scores[i]} + from->label_scores[i]));
    }
  }
}

void TsdfVolume::Insert(const BlockKey& key, std::unique_ptr<VoxelBlock> block) {
  blocks_[PackBlockKey(key)] = std::move(block);
}

TsdfVolume TsdfVolume::Take(const std::function<bool(const BlockKey&)>& take) {
  TsdfVolume taken(options_);
  for (auto it = blocks_.begin(); it != blocks_.end();) {
    if (take(UnpackBlockKey(it->first))) {
      taken.blocks_.emplace(it->first, std::move(it->second));
      it = blocks_.erase(it);
    } else {
      ++it;
    }
  }
  return taken;
}

std::unique_ptr<VoxelBlock> TsdfVolume::NewBlock() const {
  auto block = std::make_unique<VoxelBlock>();
  block->label_scores.assign(static_cast<size_t>(kBlockVoxels) * options_.label_classes, 0);
  return block;
}

std::vector<BlockKey> TsdfVolume::TouchedBlocks(const cv::Mat& depth_m, const PinholeCamera& camera,
                                                const Pose& world_from_cam,
                                                int64_t* valid_pixels) const {
  const float max_depth = static_cast<float>(options_.max_depth_m);
  const double trunc = options_.truncation_m();
  const double inv_block = 1.0 / options_.block_m();
  // Samples along the truncation band of each ray, at most half a block apart.
  const int samples = static_cast<int>(std::ceil(2 * trunc / (0.5 * options_.block_m()))) + 1;
  const int stride = options_.pixel_stride;
  std::vector<uint64_t> keys;
  int64_t valid = 0;
#pragma omp parallel reduction(+ : valid)
  {
    std::vector<uint64_t> local;
    uint64_t last = ~uint64_t{0};
#pragma omp for schedule(dynamic, 4) nowait
    for (int v = 0; v < depth_m.rows; v += stride) {
      const float* row = depth_m.ptr<float>(v);
      for (int u = 0; u < depth_m.cols; u += stride) {
        const float d = row[u];
        if (!ValidDepth(d, max_depth)) continue;
        ++valid;
        const Vec3 ray = camera.Unproject(u, v, 1.0);
        for (int s = 0; s < samples; ++s) {
          const double z = d - trunc + 2 * trunc * s / std::max(1, samples - 1);
          if (z <= 0) continue;
          const Vec3 p = world_from_cam * (ray * z) * inv_block;
          const uint64_t key = PackBlockKey(BlockKey(static_cast<int>(std::floor(p.x())),
                                                     static_cast<int>(std::floor(p.y())),
                                                     static_cast<int>(std::floor(p.z()))));
          if (key != last) local.push_back(key);
          last = key;
        }
      }
    }
#pragma omp critical
    keys.insert(keys.end(), local.begin(), local.end());
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  *valid_pixels = valid * stride * stride;  // estimate over all pixels
  std::vector<BlockKey> out;
  out.reserve(keys.size());
  for (uint64_t k : keys) out.push_back(UnpackBlockKey(k));
  return out;
}

IntegrationStats TsdfVolume::Integrate(const cv::Mat& depth_m, const cv::Mat& color,
                                       const PinholeCamera& camera, const Pose& world_from_cam,
                                       const std::function<bool(const BlockKey&)>& allow,
                                       const cv::Mat& sigma_m) {
  if (depth_m.type() != CV_32FC1 || depth_m.cols != camera.width || depth_m.rows != camera.height) {
    throw Error("depth map: expected CV_32FC1 of " + std::to_string(camera.width) + "x" +
                std::to_string(camera.height) + " pixels, got type " +
                std::to_string(depth_m.type()) + " of " + std::to_string(depth_m.cols) + "x" +
                std::to_string(depth_m.rows));
  }
  if (!color.empty() &&
      (color.size() != depth_m.size() || (color.type() != CV_8UC3 && color.type() != CV_8UC1))) {
    throw Error("colour image: expected CV_8UC1 or CV_8UC3 of the depth map's size");
  }
  // Without a sigma map the depth is exact (ground truth): weight 1 and the fixed truncation.
  const bool by_sigma = options_.weighting == TsdfOptions::Weighting::kSigma && !sigma_m.empty();
  if (by_sigma && (sigma_m.type() != CV_32FC1 || sigma_m.size() != depth_m.size())) {
    throw Error("depth sigma map: sigma weighting needs CV_32FC1 of the depth map's size");
  }
  IntegrationStats stats;
  std::vector<VoxelBlock*> blocks;
  std::vector<BlockKey> keys;
  for (const BlockKey& key : TouchedBlocks(depth_m, camera, world_from_cam, &stats.valid_pixels)) {
    if (allow && !allow(key)) continue;
    auto& slot = blocks_[PackBlockKey(key)];
    if (!slot) {
      slot = NewBlock();
      ++stats.new_blocks;
    }
    blocks.push_back(slot.get());
    keys.push_back(key);
  }
  stats.blocks = static_cast<int64_t>(blocks.size());

  const Eigen::Isometry3f cam_from_world = world_from_cam.inverse().cast<float>();
  const Eigen::Matrix3f step = cam_from_world.linear() * static_cast<float>(options_.voxel_m);
  const float fx = camera.fx, fy = camera.fy, cx = camera.cx, cy = camera.cy;
  const float max_depth = static_cast<float>(options_.max_depth_m);
  const float trunc = static_cast<float>(options_.truncation_m());
  const float inv_trunc = 1.0f / trunc;
  const float voxel = static_cast<float>(options_.voxel_m);
  const float max_weight = static_cast<float>(options_.max_weight);
  const bool inverse_square = options_.weighting == TsdfOptions::Weighting::kInverseSquare;
  const auto sigma_ref = static_cast<float>(options_.sigma_ref_m);
  const auto sigma_truncation = static_cast<float>(options_.sigma_truncation);
  const int width = depth_m.cols, height = depth_m.rows;
  const int64_t n = static_cast<int64_t>(blocks.size());
#pragma omp parallel for schedule(dynamic, 8)
  for (int64_t b = 0; b < n; ++b) {
    VoxelBlock& block = *blocks[b];
    const Eigen::Vector3f origin =
        cam_from_world * (keys[b].cast<float>() * static_cast<float>(options_.block_m()));
    for (int z = 0; z < kBlockSide; ++z) {
      for (int y = 0; y < kBlockSide; ++y) {
        Eigen::Vector3f p = origin + step.col(1) * y + step.col(2) * z;
        for (int x = 0; x < kBlockSide; ++x, p += step.col(0)) {
          if (p.z() <= 0) continue;
          const float inv_z = 1.0f / p.z();
          const float pu = fx * p.x() * inv_z + cx + 0.5f, pv = fy * p.y() * inv_z + cy + 0.5f;
          if (!(pu >= 0 && pv >= 0 && pu < width && pv < height)) continue;
          const int u = static_cast<int>(pu), v = static_cast<int>(pv);  // nearest pixel
          const float d = depth_m.at<float>(v, u);
          if (!ValidDepth(d, max_depth)) continue;
          const float sdf = d - p.z();
          float w = inverse_square ? std::min(1.0f, inv_z * inv_z) : 1.0f;
          float t = trunc, inv_t = inv_trunc;
          if (by_sigma) {
            const float sigma = sigma_m.at<float>(v, u);
            if (!(sigma > 0)) continue;
            w = std::min(1.0f, sigma_ref * sigma_ref / (sigma * sigma));
            if (sigma_truncation * sigma > trunc) {
              t = sigma_truncation * sigma;
              inv_t = 1.0f / t;
            }
          }
          if (sdf < -t) continue;
          const float tsdf = std::min(1.0f, sdf * inv_t);
          // Behind the surface the observation is less certain (thin objects, grazing rays
          // near silhouettes): the weight falls linearly from one voxel to the truncation.
          if (sdf < -voxel) w *= (t + sdf) / (t - voxel);
          Voxel& cell = block.voxels[VoxelBlock::Index(x, y, z)];
          std::array<uint8_t, 3> rgb = {128, 128, 128};
          if (color.type() == CV_8UC3) {
            const auto& bgr = color.at<cv::Vec3b>(v, u);
            rgb = {bgr[2], bgr[1], bgr[0]};
          } else if (!color.empty()) {
            rgb.fill(color.at<uint8_t>(v, u));
          }
          Blend(cell, tsdf, rgb, w, max_weight);
        }
      }
    }
  }
  return stats;
}

const VoxelBlock* BlockSource::Find(const BlockKey& key) const {
  for (const TsdfVolume* volume : volumes_) {
    if (const VoxelBlock* block = volume->Find(key)) return block;
  }
  return nullptr;
}

}  // namespace semap
