#include "fusion/mesh_extraction.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>

namespace semap {
namespace {

constexpr int kSide = kBlockSide + 1;  // a block's voxels and the first layer of its neighbours
constexpr float kSaturated = 0.999f;

struct Sample {
  float tsdf = 1, weight = 0;
  std::array<uint8_t, 3> rgb{};
};

struct Vertex {
  EdgeKey key;
  Eigen::Vector3f position;
  std::array<uint8_t, 3> rgb;
};

using Triangle = std::array<Vertex, 3>;

Eigen::Vector3i Offset(int corner) { return {corner & 1, (corner >> 1) & 1, (corner >> 2) & 1}; }

// The cell at local (x, y, z) of a gathered block.
class Cell {
 public:
  Cell(const std::vector<Sample>& grid, const Eigen::Vector3i& local, const Eigen::Vector3i& global,
       float voxel_m)
      : global_(global), voxel_m_(voxel_m) {
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3i p = local + Offset(c);
      corners_[c] = &grid[p.x() + kSide * (p.y() + kSide * p.z())];
    }
  }

  // False when a corner is unobserved, all corners have one sign, or both saturate.
  bool HasSurface() const {
    float lo = 1, hi = -1;
    for (const Sample* s : corners_) {
      if (s->weight <= 0) return false;
      lo = std::min(lo, s->tsdf);
      hi = std::max(hi, s->tsdf);
    }
    return lo < 0 && hi >= 0 && !(lo <= -kSaturated && hi >= kSaturated);
  }
  bool Inside(int corner) const { return corners_[corner]->tsdf < 0; }
  float Value(int corner) const { return corners_[corner]->tsdf; }

  // The crossing on the edge from `lower` to lower + Offset(dir); always interpolated from the
  // lower end, so every cell sharing the edge computes the same bits.
  Vertex On(int lower, int dir) const {
    const Sample& a = *corners_[lower];
    const Sample& b = *corners_[lower + dir];
    const float t = a.tsdf / (a.tsdf - b.tsdf);
    Vertex v;
    v.key = {global_ + Offset(lower), static_cast<uint8_t>(dir)};
    v.position = (v.key.voxel.cast<float>() + t * Offset(dir).cast<float>()) * voxel_m_;
    for (int c = 0; c < 3; ++c) {
      v.rgb[c] = static_cast<uint8_t>(std::lround(a.rgb[c] + t * (b.rgb[c] - a.rgb[c])));
    }
    return v;
  }

 private:
  std::array<const Sample*, 8> corners_;
  Eigen::Vector3i global_;
  float voxel_m_;
};

// Six tetrahedra sharing the cell diagonal 0-7: corner chains 0 < a < a|b < 7 (Kuhn).
void MarchTetrahedra(const Cell& cell, std::vector<Triangle>* out) {
  static constexpr int kAxes[6][2] = {{1, 2}, {1, 4}, {2, 1}, {2, 4}, {4, 1}, {4, 2}};
  for (const auto& axes : kAxes) {
    const int tet[4] = {0, axes[0], axes[0] | axes[1], 7};
    int inside[4], outside[4], ni = 0, no = 0;
    for (int c : tet) (cell.Inside(c) ? inside[ni++] : outside[no++]) = c;
    if (ni == 0 || no == 0) continue;
    // Corners of a tetrahedron form a chain, so the lower end of an edge is the smaller one.
    auto on = [&](int a, int b) {
      return cell.On(std::min(a, b), std::max(a, b) - std::min(a, b));
    };
    Eigen::Vector3f towards_free = Eigen::Vector3f::Zero();
    for (int i = 0; i < no; ++i) towards_free += Offset(outside[i]).cast<float>() / no;
    for (int i = 0; i < ni; ++i) towards_free -= Offset(inside[i]).cast<float>() / ni;
    auto emit = [&](Triangle t) {
      const Eigen::Vector3f n =
          (t[1].position - t[0].position).cross(t[2].position - t[0].position);
      if (n.dot(towards_free) < 0) std::swap(t[1], t[2]);
      out->push_back(t);
    };
    if (ni == 1 || no == 1) {
      const int apex = ni == 1 ? inside[0] : outside[0];
      const int* rest = ni == 1 ? outside : inside;
      emit({on(apex, rest[0]), on(apex, rest[1]), on(apex, rest[2])});
    } else {
      const Vertex q[4] = {on(inside[0], outside[0]), on(inside[0], outside[1]),
                           on(inside[1], outside[1]), on(inside[1], outside[0])};
      emit({q[0], q[1], q[2]});
      emit({q[0], q[2], q[3]});
    }
  }
}

// The four corners of each cell face, counter-clockwise seen from outside the cell.
using FaceTable = std::array<std::array<int, 4>, 6>;
FaceTable MakeFaces() {
  FaceTable faces;
  for (int axis = 0; axis < 3; ++axis) {
    const int u = 1 << ((axis + 1) % 3), v = 1 << ((axis + 2) % 3);
    for (int side = 0; side < 2; ++side) {
      const int base = side << axis;
      std::array<int, 4> f = {base, base | u, base | u | v, base | v};  // CCW about +axis
      if (side == 0) std::reverse(f.begin(), f.end());
      faces[axis * 2 + side] = f;
    }
  }
  return faces;
}

// Marching cubes without a case table: on each face, segments separate the inside corners from
// the outside ones (a face with four crossings is split by the mean of its corners); the
// segments, directed from an outside-to-inside crossing to an inside-to-outside one, chain into
// closed loops, each triangulated as a fan.
void MarchCube(const Cell& cell, std::vector<Triangle>* out) {
  static const FaceTable kFaces = MakeFaces();
  auto edge_id = [](int a, int b) {
    const int lower = std::min(a, b);
    return lower * 3 + (std::max(a, b) - lower == 1 ? 0 : std::max(a, b) - lower == 2 ? 1 : 2);
  };
  std::array<int, 24> next;
  next.fill(-1);
  for (const auto& face : kFaces) {
    int crossing[4], n = 0, first_entry = -1;
    for (int k = 0; k < 4; ++k) {
      const int a = face[k], b = face[(k + 1) % 4];
      if (cell.Inside(a) == cell.Inside(b)) continue;
      if (cell.Inside(a) && first_entry < 0) first_entry = n;  // inside -> outside: "A"
      crossing[n++] = edge_id(a, b);
    }
    if (n == 0) continue;
    auto at = [&](int i) { return crossing[(first_entry + i) % n]; };  // A1 B1 [A2 B2]
    if (n == 2) {
      next[at(1)] = at(0);
    } else {
      float mean = 0;
      for (int c : face) mean += cell.Value(c) / 4;
      if (mean < 0) {  // inside connected across the face: cut off the outside corners
        next[at(1)] = at(0);
        next[at(3)] = at(2);
      } else {
        next[at(1)] = at(2);
        next[at(3)] = at(0);
      }
    }
  }
  static constexpr int kDir[3] = {1, 2, 4};
  std::array<bool, 24> done{};
  for (int start = 0; start < 24; ++start) {
    if (next[start] < 0 || done[start]) continue;
    std::vector<Vertex> loop;
    for (int e = start; !done[e]; e = next[e]) {
      done[e] = true;
      loop.push_back(cell.On(e / 3, kDir[e % 3]));
    }
    for (size_t i = 1; i + 1 < loop.size(); ++i) out->push_back({loop[0], loop[i], loop[i + 1]});
  }
}

// The block's voxels plus the first voxel layer of its +x, +y, +z neighbours (weight 0 where
// a neighbour is missing).
std::vector<Sample> Gather(const BlockSource& source, const BlockKey& key) {
  std::vector<Sample> grid(kSide * kSide * kSide);
  for (int n = 0; n < 8; ++n) {
    const VoxelBlock* block = source.Find(key + Offset(n));
    if (block == nullptr) continue;
    const Eigen::Vector3i lo = Offset(n) * kBlockSide;
    const Eigen::Vector3i hi =
        lo + Eigen::Vector3i::Constant(kBlockSide) - Offset(n) * (kBlockSide - 1);
    for (int z = lo.z(); z < hi.z(); ++z) {
      for (int y = lo.y(); y < hi.y(); ++y) {
        for (int x = lo.x(); x < hi.x(); ++x) {
          const Voxel& v = block->voxels[VoxelBlock::Index(x - lo.x(), y - lo.y(), z - lo.z())];
          grid[x + kSide * (y + kSide * z)] = {v.tsdf, v.weight, v.rgb};
        }
      }
    }
  }
  return grid;
}

}  // namespace

ExtractedMesh ExtractMesh(const BlockSource& source, const std::vector<BlockKey>& blocks,
                          double voxel_m, MeshMethod method) {
  const int64_t n = static_cast<int64_t>(blocks.size());
  std::vector<std::vector<Triangle>> per_block(blocks.size());
#pragma omp parallel for schedule(dynamic, 8)
  for (int64_t b = 0; b < n; ++b) {
    const std::vector<Sample> grid = Gather(source, blocks[b]);
    for (int z = 0; z < kBlockSide; ++z) {
      for (int y = 0; y < kBlockSide; ++y) {
        for (int x = 0; x < kBlockSide; ++x) {
          const Eigen::Vector3i local(x, y, z);
          const Cell cell(grid, local, blocks[b] * kBlockSide + local, static_cast<float>(voxel_m));
          if (!cell.HasSurface()) continue;
          if (method == MeshMethod::kTetrahedra) {
            MarchTetrahedra(cell, &per_block[b]);
          } else {
            MarchCube(cell, &per_block[b]);
          }
        }
      }
    }
  }
  ExtractedMesh result;
  TriangleMesh& mesh = result.mesh;
  size_t triangles = 0;
  for (const auto& t : per_block) triangles += t.size();
  std::unordered_map<EdgeKey, int, EdgeKeyHash> index;
  index.reserve(triangles);  // about half as many vertices as faces on a closed surface
  mesh.faces.reserve(triangles);
  for (const auto& block : per_block) {
    for (const Triangle& t : block) {
      Eigen::Vector3i face;
      for (int i = 0; i < 3; ++i) {
        const auto [it, added] = index.try_emplace(t[i].key, static_cast<int>(index.size()));
        if (added) {
          mesh.vertices.push_back(t[i].position);
          mesh.vertex_colors.push_back(t[i].rgb);
          result.vertex_edges.push_back(t[i].key);
        }
        face[i] = it->second;
      }
      mesh.faces.push_back(face);
    }
  }
  return result;
}

}  // namespace semap
