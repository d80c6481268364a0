#include "synth/zoning.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <utility>

#include "core/error.h"

namespace semap::synth {
namespace {

constexpr int kBlockCells = 32;
constexpr int kBlockVertices = kBlockCells + 1;
constexpr double kLatticeM = 2.0;

int64_t BlockKey(int64_t bi, int64_t bj) { return (bi << 32) ^ (bj & 0xFFFFFFFF); }

int64_t FloorDiv(int64_t a, int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

}  // namespace

GroundHeight::GroundHeight(const Polyline& camera_path, double camera_height_m, double margin_m) {
  const StreetNetwork path({camera_path});
  Eigen::Vector2d lo(std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
  Eigen::Vector2d hi = -lo;
  for (const Vec3& p : camera_path.points()) {
    lo = lo.cwiseMin(Horizontal(p));
    hi = hi.cwiseMax(Horizontal(p));
  }
  origin_ = lo.array() - margin_m;
  nx_ = static_cast<int>(std::ceil((hi.x() - lo.x() + 2 * margin_m) / kLatticeM)) + 1;
  nz_ = static_cast<int>(std::ceil((hi.y() - lo.y() + 2 * margin_m) / kLatticeM)) + 1;
  std::vector<double> raw(static_cast<size_t>(nx_) * nz_);
#pragma omp parallel for schedule(dynamic, 4)
  for (int i = 0; i < nx_; ++i) {
    for (int j = 0; j < nz_; ++j) {
      const Eigen::Vector2d node = origin_ + kLatticeM * Eigen::Vector2d(i, j);
      raw[static_cast<size_t>(i) * nz_ + j] = path.NearestPoint(node, 40).y() + camera_height_m;
    }
  }
  // Two passes of a separable [1 4 6 4 1] / 16 filter (clamped at the border).
  const auto at = [&](const std::vector<double>& grid, int i, int j) {
    return grid[static_cast<size_t>(std::clamp(i, 0, nx_ - 1)) * nz_ + std::clamp(j, 0, nz_ - 1)];
  };
  constexpr std::array<double, 5> kTaps = {1 / 16.0, 4 / 16.0, 6 / 16.0, 4 / 16.0, 1 / 16.0};
  std::vector<double> tmp(raw.size());
  for (int pass = 0; pass < 2; ++pass) {
    for (int i = 0; i < nx_; ++i) {
      for (int j = 0; j < nz_; ++j) {
        double sum = 0;
        for (int k = 0; k < 5; ++k) sum += kTaps[k] * at(raw, i + k - 2, j);
        tmp[static_cast<size_t>(i) * nz_ + j] = sum;
      }
    }
    for (int i = 0; i < nx_; ++i) {
      for (int j = 0; j < nz_; ++j) {
        double sum = 0;
        for (int k = 0; k < 5; ++k) sum += kTaps[k] * at(tmp, i, j + k - 2);
        raw[static_cast<size_t>(i) * nz_ + j] = sum;
      }
    }
  }
  y_ = std::move(raw);
}

double GroundHeight::RoadY(const Eigen::Vector2d& xz) const {
  const Eigen::Vector2d g = (xz - origin_) / kLatticeM;
  const double gx = std::clamp(g.x(), 0.0, nx_ - 1.000001);
  const double gz = std::clamp(g.y(), 0.0, nz_ - 1.000001);
  const int i = static_cast<int>(gx), j = static_cast<int>(gz);
  const double tx = gx - i, tz = gz - j;
  const auto at = [&](int a, int b) { return y_[static_cast<size_t>(a) * nz_ + b]; };
  return (1 - tx) * ((1 - tz) * at(i, j) + tz * at(i, j + 1)) +
         tx * ((1 - tz) * at(i + 1, j) + tz * at(i + 1, j + 1));
}

ZoneField::ZoneField(const StreetNetwork& streets, const ZoneLimits& limits, double cell_m)
    : streets_(streets), limits_(limits), cell_m_(cell_m) {
  SEMAP_CHECK(cell_m > 0 && limits.road_m < limits.pavement_m &&
              limits.pavement_m < limits.corridor_m);
  const double block_m = kBlockCells * cell_m;
  const double half_diagonal = block_m * std::sqrt(0.5);
  const double reach = limits.corridor_m + half_diagonal;
  std::set<std::pair<int64_t, int64_t>> keys;
  for (const Polyline& line : streets.centrelines()) {
    for (double s = 0; s <= line.length() + 4.0; s += 4.0) {
      const Eigen::Vector2d p = Horizontal(line.PointAt(s));
      for (int64_t bi = std::floor((p.x() - reach) / block_m);
           bi <= std::floor((p.x() + reach) / block_m); ++bi) {
        for (int64_t bj = std::floor((p.y() - reach) / block_m);
             bj <= std::floor((p.y() + reach) / block_m); ++bj) {
          const Eigen::Vector2d centre = block_m * Eigen::Vector2d(bi + 0.5, bj + 0.5);
          if ((centre - p).norm() <= reach) keys.emplace(bi, bj);
        }
      }
    }
  }
  blocks_.reserve(keys.size());
  for (const auto& [bi, bj] : keys) {
    block_index_[BlockKey(bi, bj)] = static_cast<int>(blocks_.size());
    blocks_.push_back(Block{bi, bj, {}});
  }
  const float clamp = static_cast<float>(limits.corridor_m + 1);
  const auto& segments = streets.segments();
#pragma omp parallel for schedule(dynamic, 1)
  for (size_t b = 0; b < blocks_.size(); ++b) {
    Block& block = blocks_[b];
    const Eigen::Vector2d centre = block_m * Eigen::Vector2d(block.bi + 0.5, block.bj + 0.5);
    // Every segment within the clamp distance of any vertex of the block, so that vertices
    // shared with a neighbouring block get the identical minimum.
    const std::vector<int> candidates = streets.SegmentsNear(centre, clamp + half_diagonal + 1);
    block.distance.assign(kBlockVertices * kBlockVertices, clamp);
    for (int ci = 0; ci < kBlockVertices; ++ci) {
      for (int cj = 0; cj < kBlockVertices; ++cj) {
        const Eigen::Vector2d p =
            cell_m * Eigen::Vector2d(block.bi * kBlockCells + ci, block.bj * kBlockCells + cj);
        double best = clamp;
        for (const int id : candidates) {
          best = std::min(best, DistanceToSegment(p, segments[id].a, segments[id].b));
        }
        block.distance[ci * kBlockVertices + cj] = static_cast<float>(best);
      }
    }
  }
}

float ZoneField::VertexDistance(int64_t gi, int64_t gj) const {
  const int64_t bi = FloorDiv(gi, kBlockCells), bj = FloorDiv(gj, kBlockCells);
  const auto it = block_index_.find(BlockKey(bi, bj));
  if (it == block_index_.end()) return static_cast<float>(limits_.corridor_m + 1);
  const int ci = static_cast<int>(gi - bi * kBlockCells),
            cj = static_cast<int>(gj - bj * kBlockCells);
  return blocks_[it->second].distance[ci * kBlockVertices + cj];
}

double ZoneField::DistanceAt(const Eigen::Vector2d& xz) const {
  const double gx = xz.x() / cell_m_, gz = xz.y() / cell_m_;
  const auto gi = static_cast<int64_t>(std::floor(gx)), gj = static_cast<int64_t>(std::floor(gz));
  const double fx = gx - gi, fz = gz - gj;
  const double d00 = VertexDistance(gi, gj), d11 = VertexDistance(gi + 1, gj + 1);
  // The same diagonal as the ground mesh: triangles (00, 10, 11) and (00, 11, 01).
  if (fx >= fz) {
    const double d10 = VertexDistance(gi + 1, gj);
    return d00 + fx * (d10 - d00) + fz * (d11 - d10);
  }
  const double d01 = VertexDistance(gi, gj + 1);
  return d00 + fz * (d01 - d00) + fx * (d11 - d01);
}

Zone ZoneField::ZoneAt(const Eigen::Vector2d& xz) const {
  const double d = DistanceAt(xz);
  if (d < limits_.road_m) return Zone::kRoad;
  if (d < limits_.pavement_m) return Zone::kPavement;
  if (d < limits_.corridor_m) return Zone::kVerge;
  return Zone::kOutside;
}

void ZoneField::AppendGround(const GroundHeight& ground, const GroundStyle& style,
                             ModelBuilder* builder) const {
  const double block_m = kBlockCells * cell_m_;
  for (const Block& block : blocks_) {
    // Paving slabs run along the nearest street.
    const Eigen::Vector2d centre = block_m * Eigen::Vector2d(block.bi + 0.5, block.bj + 0.5);
    const auto& segments = streets_.segments();
    int nearest = -1;
    double nearest_d = std::numeric_limits<double>::max();
    for (const int id : streets_.SegmentsNear(centre, limits_.corridor_m + block_m)) {
      const double d = DistanceToSegment(centre, segments[id].a, segments[id].b);
      if (d < nearest_d) nearest_d = d, nearest = id;
    }
    Surface paving = style.paving;
    paving.mapping = Mapping::kPlanar;
    if (nearest >= 0) {
      const Eigen::Vector2d dir = (segments[nearest].b - segments[nearest].a).normalized();
      const Eigen::Vector2d right = RightOf(dir);
      paving.origin = Eigen::Vector3f(segments[nearest].a.x(), 0, segments[nearest].a.y());
      paving.u_axis = Eigen::Vector3f(dir.x(), 0, dir.y());
      paving.v_axis = Eigen::Vector3f(right.x(), 0, right.y());
    }
    AppendBlock(block, ground, style, builder->AddSurface(paving), builder);
  }
}

void ZoneField::AppendBlock(const Block& block, const GroundHeight& ground,
                            const GroundStyle& style, uint32_t paving_surface,
                            ModelBuilder* builder) const {
  const std::array<double, 4> thresholds = {limits_.road_m, limits_.road_m + limits_.kerb_top_m,
                                            limits_.pavement_m, limits_.corridor_m};
  const std::array<uint32_t, 4> band_surface = {style.asphalt_surface, style.kerb_surface,
                                                paving_surface, style.grass_surface};
  const std::array<uint8_t, 4> band_label = {style.road_label, style.pavement_label,
                                             style.pavement_label, style.verge_label};
  const Vec3 up(0, -1, 0);
  std::unordered_map<uint64_t, int> vertex_ids;

  const auto local_point = [&](int id) {
    const int ci = id / kBlockVertices, cj = id % kBlockVertices;
    return Eigen::Vector2d(cell_m_ * (block.bi * kBlockCells + ci),
                           cell_m_ * (block.bj * kBlockCells + cj));
  };
  const auto value = [&](int id) { return static_cast<double>(block.distance[id]); };
  const auto make_vertex = [&](uint64_t key, const Eigen::Vector2d& xz, bool raised) {
    const auto [it, inserted] = vertex_ids.try_emplace(key * 2 + (raised ? 1 : 0), -1);
    if (inserted) {
      const double y = ground.RoadY(xz) - (raised ? style.kerb_height_m : 0.0);
      it->second = builder->AddVertex(Vec3(xz.x(), y, xz.y()));
    }
    return it->second;
  };
  // A point of the polygon: a grid vertex or the iso-point of threshold t on edge (a, b).
  struct PolyPoint {
    Eigen::Vector2d xz;
    uint64_t key;
  };
  const auto edge_point = [&](int a, int b, int t) {
    if (a > b) std::swap(a, b);  // canonical order: identical in both triangles of the edge
    const double da = value(a), db = value(b);
    const double f = (thresholds[t] - da) / (db - da);
    const Eigen::Vector2d pa = local_point(a), pb = local_point(b);
    const uint64_t key =
        ((static_cast<uint64_t>(a) * kBlockVertices * kBlockVertices + b) * 4 + t) +
        (uint64_t{1} << 40);
    return PolyPoint{pa + f * (pb - pa), key};
  };

  std::vector<PolyPoint> polygon;
  const auto emit_triangle = [&](const std::array<int, 3>& tri) {
    for (int band = 0; band < 4; ++band) {
      const double lo = band == 0 ? -1.0 : thresholds[band - 1], hi = thresholds[band];
      polygon.clear();
      for (int k = 0; k < 3; ++k) {
        const int a = tri[k], b = tri[(k + 1) % 3];
        const double da = value(a), db = value(b);
        if (da >= lo && da < hi) polygon.push_back({local_point(a), static_cast<uint64_t>(a)});
        // Crossings of lo and hi along a -> b, in order along the edge.
        std::array<std::pair<double, int>, 2> crossings;
        int n = 0;
        for (const int t : {band - 1, band}) {
          if (t < 0) continue;
          if ((da < thresholds[t]) != (db < thresholds[t])) {
            crossings[n++] = {(thresholds[t] - da) / (db - da), t};
          }
        }
        if (n == 2 && crossings[1].first < crossings[0].first)
          std::swap(crossings[0], crossings[1]);
        for (int c = 0; c < n; ++c) polygon.push_back(edge_point(a, b, crossings[c].second));
      }
      // Drop repeated points (a vertex exactly on an iso-line).
      std::vector<PolyPoint> unique;
      for (const PolyPoint& p : polygon) {
        if (unique.empty() || p.xz != unique.back().xz) unique.push_back(p);
      }
      while (unique.size() > 1 && unique.front().xz == unique.back().xz) unique.pop_back();
      if (unique.size() < 3) continue;
      builder->SetPart(band_label[band], 0);
      const bool raised = band > 0;
      const int first = make_vertex(unique[0].key, unique[0].xz, raised);
      for (size_t k = 1; k + 1 < unique.size(); ++k) {
        const Eigen::Vector2d e1 = unique[k].xz - unique[0].xz,
                              e2 = unique[k + 1].xz - unique[0].xz;
        if (std::abs(e1.x() * e2.y() - e1.y() * e2.x()) < 1e-12) continue;
        builder->AddFace(first, make_vertex(unique[k].key, unique[k].xz, raised),
                         make_vertex(unique[k + 1].key, unique[k + 1].xz, raised),
                         band_surface[band], up);
      }
    }
    // The kerb face along the road iso-line, facing the road.
    std::array<PolyPoint, 2> kerb;
    int n = 0;
    Eigen::Vector2d road_side = Eigen::Vector2d::Zero();
    for (int k = 0; k < 3; ++k) {
      const int a = tri[k], b = tri[(k + 1) % 3];
      if (value(a) < thresholds[0]) road_side = local_point(a);
      if ((value(a) < thresholds[0]) != (value(b) < thresholds[0]) && n < 2) {
        kerb[n++] = edge_point(a, b, 0);
      }
    }
    if (n == 2 && kerb[0].xz != kerb[1].xz) {
      builder->SetPart(style.pavement_label, 0);
      const int a0 = make_vertex(kerb[0].key, kerb[0].xz, false);
      const int b0 = make_vertex(kerb[1].key, kerb[1].xz, false);
      const int a1 = make_vertex(kerb[0].key, kerb[0].xz, true);
      const int b1 = make_vertex(kerb[1].key, kerb[1].xz, true);
      const Eigen::Vector2d out = road_side - 0.5 * (kerb[0].xz + kerb[1].xz);
      const Vec3 outward(out.x(), 0, out.y());
      builder->AddFace(a0, b0, b1, style.kerb_surface, outward);
      builder->AddFace(a0, b1, a1, style.kerb_surface, outward);
    }
  };

  for (int ci = 0; ci < kBlockCells; ++ci) {
    for (int cj = 0; cj < kBlockCells; ++cj) {
      const int v00 = ci * kBlockVertices + cj, v10 = v00 + kBlockVertices;
      const int v01 = v00 + 1, v11 = v10 + 1;
      bool any_inside = false;
      for (const int v : {v00, v10, v01, v11}) any_inside |= value(v) < limits_.corridor_m;
      if (!any_inside) continue;
      emit_triangle({v00, v10, v11});
      emit_triangle({v00, v11, v01});
    }
  }
}

}  // namespace semap::synth
