#include "ui/workspace/voxel_layer.h"

#include <array>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "core/error.h"
#include "octree/semantic_octree.h"

namespace semap::ui {

namespace {

constexpr int kTreeDepth = 16;  // OctoMap's fixed depth

struct Cell {
  std::vector<double> votes;  // per class, leaf volume x score share
  double free_volume = 0, occupied_volume = 0;
};

// Cell index x, y, z at side leaf_m * 2^k[3].
using Key = std::array<int64_t, 4>;

struct KeyHash {
  size_t operator()(const Key& k) const {
    return static_cast<size_t>(k[0] * 73856093 ^ k[1] * 19349663 ^ k[2] * 83492791 ^ k[3]);
  }
};

using CellMap = std::unordered_map<Key, Cell, KeyHash>;

double CellSize(double leaf_m, int64_t exponent) {
  return leaf_m * std::ldexp(1.0, static_cast<int>(exponent));
}

// Leaves merged into cells of 2^exponent leaves; a pruned leaf larger than that stays whole.
CellMap Aggregate(const SemanticOctree& octree, const VoxelLayerOptions& options, double leaf_m,
                  int exponent) {
  CellMap cells;
  const int classes = octree.num_classes();
  octree.ForEachLeaf([&](const OctreeLeaf& leaf) {
    if (!leaf.occupied && !options.show_free) return true;
    const int leaf_exponent = static_cast<int>(std::lround(std::log2(leaf.size_m / leaf_m)));
    const int e = std::max(exponent, leaf_exponent);
    const double cell_m = CellSize(leaf_m, e);
    const Key key = {static_cast<int64_t>(std::floor(leaf.centre.x() / cell_m)),
                     static_cast<int64_t>(std::floor(leaf.centre.y() / cell_m)),
                     static_cast<int64_t>(std::floor(leaf.centre.z() / cell_m)), e};
    Cell& cell = cells[key];
    const double volume = leaf.size_m * leaf.size_m * leaf.size_m;
    (leaf.occupied ? cell.occupied_volume : cell.free_volume) += volume;
    if (leaf.occupied && !leaf.scores.empty()) {
      cell.votes.resize(classes, 0.0);
      double total = 0;
      for (uint16_t s : leaf.scores) total += s;
      for (int c = 0; c < classes && total > 0; ++c)
        cell.votes[c] += volume * leaf.scores[c] / total;
    } else if (leaf.occupied && leaf.label >= 0 && leaf.label < classes) {
      cell.votes.resize(classes, 0.0);
      cell.votes[leaf.label] += volume;
    }
    return true;
  });
  return cells;
}

}  // namespace

VoxelSet CollectVoxels(const SemanticOctree& octree, const VoxelLayerOptions& options) {
  if (options.max_level < 1 || options.max_level > kTreeDepth) {
    throw Error("octree level must be in 1..16, got " + std::to_string(options.max_level));
  }
  const double leaf_m = octree.options().resolution_m;
  VoxelSet out;
  CellMap cells;
  for (int level = options.max_level; level >= 1; --level) {
    cells = Aggregate(octree, options, leaf_m, kTreeDepth - level);
    out.level = level;
    if (cells.size() <= options.max_voxels) break;
  }
  for (const auto& [key, cell] : cells) {
    const bool is_free = cell.occupied_volume == 0;
    const double cell_m = CellSize(leaf_m, key[3]);
    out.centres.push_back(
        Eigen::Vector3d((key[0] + 0.5) * cell_m, (key[1] + 0.5) * cell_m, (key[2] + 0.5) * cell_m)
            .cast<float>());
    out.sizes.push_back(static_cast<float>(cell_m));
    uint8_t label = 255;
    float confidence = 0;
    if (!is_free && !cell.votes.empty()) {
      double total = 0, best = -1;
      for (size_t c = 0; c < cell.votes.size(); ++c) {
        total += cell.votes[c];
        if (cell.votes[c] > best) best = cell.votes[c], label = static_cast<uint8_t>(c);
      }
      confidence = total > 0 ? static_cast<float>(best / total) : 0;
    }
    out.labels.push_back(label);
    out.confidence.push_back(confidence);
    out.free.push_back(is_free ? 1 : 0);
  }
  return out;
}

VoxelSet CoarsenVoxels(const VoxelSet& voxels, size_t max_cubes) {
  SEMAP_CHECK(max_cubes > 0);
  VoxelSet occupied;
  occupied.level = voxels.level;
  float smallest = std::numeric_limits<float>::infinity();
  for (size_t i = 0; i < voxels.centres.size(); ++i) {
    if (voxels.free[i] != 0) continue;
    occupied.centres.push_back(voxels.centres[i]);
    occupied.sizes.push_back(voxels.sizes[i]);
    occupied.labels.push_back(voxels.labels[i]);
    occupied.confidence.push_back(voxels.confidence[i]);
    occupied.free.push_back(0);
    smallest = std::min(smallest, voxels.sizes[i]);
  }
  if (occupied.centres.size() <= max_cubes) return occupied;
  struct Merged {
    std::vector<std::pair<uint8_t, double>> volume;      // per label
    std::vector<std::pair<uint8_t, double>> confidence;  // per label, volume-weighted sum
  };
  const auto add = [](std::vector<std::pair<uint8_t, double>>& per_label, uint8_t label,
                      double value) {
    for (auto& [l, v] : per_label) {
      if (l == label) {
        v += value;
        return;
      }
    }
    per_label.emplace_back(label, value);
  };
  for (int doublings = 1;; ++doublings) {
    const double side = std::ldexp(static_cast<double>(smallest), doublings);
    std::unordered_map<Key, Merged, KeyHash> cells;
    for (size_t i = 0; i < occupied.centres.size(); ++i) {
      const Eigen::Vector3f& c = occupied.centres[i];
      const Key key = {static_cast<int64_t>(std::floor(c.x() / side)),
                       static_cast<int64_t>(std::floor(c.y() / side)),
                       static_cast<int64_t>(std::floor(c.z() / side)), 0};
      Merged& cell = cells[key];
      const double volume = std::pow(static_cast<double>(occupied.sizes[i]), 3);
      add(cell.volume, occupied.labels[i], volume);
      add(cell.confidence, occupied.labels[i], volume * occupied.confidence[i]);
    }
    if (cells.size() > max_cubes) continue;
    VoxelSet out;
    out.level = std::max(1, occupied.level - doublings);
    for (const auto& [key, cell] : cells) {
      const auto best =
          std::max_element(cell.volume.begin(), cell.volume.end(),
                           [](const auto& a, const auto& b) { return a.second < b.second; });
      double confidence = 0;
      for (const auto& [label, sum] : cell.confidence) {
        if (label == best->first) confidence = sum / best->second;
      }
      out.centres.emplace_back((key[0] + 0.5) * side, (key[1] + 0.5) * side, (key[2] + 0.5) * side);
      out.sizes.push_back(static_cast<float>(side));
      out.labels.push_back(best->first);
      out.confidence.push_back(static_cast<float>(confidence));
      out.free.push_back(0);
    }
    return out;
  }
}

int FirstVoxelOnRay(const VoxelSet& voxels, const Eigen::Vector3d& origin,
                    const Eigen::Vector3d& direction, bool include_free, double* t) {
  int best = -1;
  double best_t = std::numeric_limits<double>::infinity();
  const Eigen::Vector3d inv = direction.cwiseInverse();
  for (size_t i = 0; i < voxels.centres.size(); ++i) {
    if (voxels.free[i] != 0 && !include_free) continue;
    const Eigen::Vector3d c = voxels.centres[i].cast<double>();
    const double h = 0.5 * voxels.sizes[i];
    // Slab test: the entry is the latest of the three slabs' entries.
    double enter = 0, leave = best_t;
    for (int a = 0; a < 3; ++a) {
      double t0 = (c[a] - h - origin[a]) * inv[a], t1 = (c[a] + h - origin[a]) * inv[a];
      if (t0 > t1) std::swap(t0, t1);
      enter = std::max(enter, t0);
      leave = std::min(leave, t1);
      if (!(enter <= leave)) break;
    }
    if (enter <= leave && enter < best_t) {
      best_t = enter;
      best = static_cast<int>(i);
    }
  }
  if (t != nullptr) *t = best_t;
  return best;
}

}  // namespace semap::ui
