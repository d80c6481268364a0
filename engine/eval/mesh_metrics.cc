#include "eval/mesh_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace semap {
namespace {

uint64_t PackCell(int64_t x, int64_t y, int64_t z) {
  constexpr uint64_t kMask = (uint64_t{1} << 21) - 1;
  return (static_cast<uint64_t>(x) & kMask) | ((static_cast<uint64_t>(y) & kMask) << 21) |
         ((static_cast<uint64_t>(z) & kMask) << 42);
}

Eigen::AlignedBox3d BoxOf(const std::vector<Eigen::Vector3f>& points) {
  Eigen::AlignedBox3d box;
  for (const auto& p : points) box.extend(p.cast<double>());
  return box;
}

// Whether each of `points` lies within `threshold_m` of `mesh`.
std::vector<uint8_t> Within(const std::vector<Eigen::Vector3f>& points, const TriangleMesh& mesh,
                            double threshold_m) {
  std::vector<uint8_t> within(points.size(), 0);
  if (points.empty()) return within;
  const MeshDistance distance(mesh, threshold_m, BoxOf(points));
  const auto n = static_cast<int64_t>(points.size());
#pragma omp parallel for schedule(dynamic, 256)
  for (int64_t i = 0; i < n; ++i) {
    within[i] = distance.Distance(points[i].cast<double>()) <= threshold_m ? 1 : 0;
  }
  return within;
}

double SharePct(const std::vector<uint8_t>& flags) {
  if (flags.empty()) return 0;
  int64_t n = 0;
  for (uint8_t f : flags) n += f;
  return 100.0 * n / static_cast<double>(flags.size());
}

// Per band of `distance` (kMeshBandEdgesM): how many points, and how many of them are flagged 1;
// points flagged above 1 ("not scored") and outside the bands are left out.
void AddToBands(const std::vector<float>& distance, const std::vector<uint8_t>& flags,
                std::vector<int64_t>& count, std::vector<int64_t>& flagged) {
  const size_t bands = kMeshBandEdgesM.size() - 1;
  count.assign(bands, 0);
  flagged.assign(bands, 0);
  for (size_t i = 0; i < distance.size() && i < flags.size(); ++i) {
    if (flags[i] > 1) continue;
    const auto it = std::upper_bound(kMeshBandEdgesM.begin(), kMeshBandEdgesM.end(), distance[i]);
    if (it == kMeshBandEdgesM.begin() || it == kMeshBandEdgesM.end()) continue;
    const auto band = static_cast<size_t>(it - kMeshBandEdgesM.begin()) - 1;
    ++count[band];
    flagged[band] += flags[i];
  }
}

}  // namespace

double PointTriangleDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                             const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  // Closest point on a triangle by Voronoi regions (Ericson, Real-Time Collision Detection).
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + ab * (d1 / (d1 - d3)))).norm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + ac * (d2 / (d2 - d6)))).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).norm();
  }
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0)) return std::min({ap.norm(), bp.norm(), cp.norm()});  // degenerate
  return (p - (a + ab * (vb / denom) + ac * (vc / denom))).norm();
}

MeshDistance::MeshDistance(const TriangleMesh& mesh, double max_distance_m,
                           const Eigen::AlignedBox3d& region)
    : mesh_(mesh), max_distance_m_(max_distance_m), cell_m_(4 * max_distance_m) {
  if (region.isEmpty()) return;
  Eigen::AlignedBox3d grown = region;
  grown.min().array() -= max_distance_m;
  grown.max().array() += max_distance_m;
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    Eigen::AlignedBox3d box;
    for (int i = 0; i < 3; ++i) box.extend(mesh.vertices[mesh.faces[f][i]].cast<double>());
    box.min().array() -= max_distance_m;
    box.max().array() += max_distance_m;
    if (!box.intersects(grown)) continue;
    box = box.intersection(grown);
    const Eigen::Array3d lo = (box.min() / cell_m_).array().floor();
    const Eigen::Array3d hi = (box.max() / cell_m_).array().floor();
    for (double z = lo.z(); z <= hi.z(); ++z) {
      for (double y = lo.y(); y <= hi.y(); ++y) {
        for (double x = lo.x(); x <= hi.x(); ++x) {
          cells_[PackCell(static_cast<int64_t>(x), static_cast<int64_t>(y),
                          static_cast<int64_t>(z))]
              .push_back(static_cast<uint32_t>(f));
        }
      }
    }
  }
}

uint64_t MeshDistance::CellOf(const Eigen::Vector3d& p) const {
  const Eigen::Array3d c = (p / cell_m_).array().floor();
  return PackCell(static_cast<int64_t>(c.x()), static_cast<int64_t>(c.y()),
                  static_cast<int64_t>(c.z()));
}

double MeshDistance::Distance(const Eigen::Vector3d& p) const {
  double best = std::numeric_limits<double>::infinity();
  const auto it = cells_.find(CellOf(p));
  if (it == cells_.end()) return best;
  for (uint32_t f : it->second) {
    const Eigen::Vector3i& face = mesh_.faces[f];
    best = std::min(best, PointTriangleDistance(p, mesh_.vertices[face[0]].cast<double>(),
                                                mesh_.vertices[face[1]].cast<double>(),
                                                mesh_.vertices[face[2]].cast<double>()));
  }
  return best <= max_distance_m_ ? best : std::numeric_limits<double>::infinity();
}

void SurfaceSampler::Add(const cv::Mat& depth_m, const PinholeCamera& camera,
                         const Pose& world_from_cam, double max_depth_m, int stride) {
  for (int v = 0; v < depth_m.rows; v += stride) {
    for (int u = 0; u < depth_m.cols; u += stride) {
      const float d = depth_m.at<float>(v, u);
      if (!(d > 0 && d <= max_depth_m)) continue;
      const Vec3 p = world_from_cam * camera.Unproject(u, v, d);
      const Eigen::Array3d c = (p / cell_m_).array().floor();
      points_.try_emplace(PackCell(static_cast<int64_t>(c.x()), static_cast<int64_t>(c.y()),
                                   static_cast<int64_t>(c.z())),
                          p.cast<float>());
    }
  }
}

std::vector<Eigen::Vector3f> SurfaceSampler::Points() const {
  std::vector<Eigen::Vector3f> points;
  points.reserve(points_.size());
  for (const auto& entry : points_) points.push_back(entry.second);
  return points;
}

nlohmann::json MeshAccuracy::ToJson() const {
  nlohmann::json j = {{"threshold_m", threshold_m},
                      {"vertices", vertices},
                      {"accuracy_pct", accuracy_pct},
                      {"surface_samples", surface_samples},
                      {"completeness_pct", completeness_pct}};
  if (bands.empty()) return j;
  j["bands"] = nlohmann::json::array();
  for (const MeshAccuracyBand& b : bands) {
    j["bands"].push_back({{"min_m", b.min_m},
                          {"max_m", b.max_m},
                          {"vertices", b.vertices},
                          {"accuracy_pct", b.accuracy_pct},
                          {"surface_samples", b.surface_samples},
                          {"completeness_pct", b.completeness_pct}});
  }
  return j;
}

std::vector<float> DistanceToPath(const std::vector<Eigen::Vector3f>& points,
                                  const std::vector<Eigen::Vector3d>& centres, double max_m) {
  std::vector<float> distance(points.size(), std::numeric_limits<float>::infinity());
  if (centres.empty()) return distance;
  // Centres by grid cell over x-z; a point searches rings of cells around its own until the
  // ring is farther than the best centre found.
  constexpr double kCell = 8;
  std::unordered_map<uint64_t, std::vector<Eigen::Vector2d>> grid;
  const auto cell_of = [](double v) { return static_cast<int64_t>(std::floor(v / kCell)); };
  for (const Eigen::Vector3d& c : centres) {
    if (!c.allFinite()) continue;  // a lost pose
    grid[PackCell(cell_of(c.x()), 0, cell_of(c.z()))].emplace_back(c.x(), c.z());
  }
  if (grid.empty()) return distance;
  const int max_ring = static_cast<int>(std::ceil(max_m / kCell)) + 1;
  const auto n = static_cast<int64_t>(points.size());
#pragma omp parallel for schedule(dynamic, 1024)
  for (int64_t i = 0; i < n; ++i) {
    if (!points[i].allFinite()) continue;
    const Eigen::Vector2d p(points[i].x(), points[i].z());
    const int64_t cx = cell_of(p.x()), cz = cell_of(p.y());
    double best = std::numeric_limits<double>::infinity();
    for (int r = 0; r <= max_ring && best > (r - 1) * kCell; ++r) {
      for (int64_t dx = -r; dx <= r; ++dx) {
        for (int64_t dz = -r; dz <= r; ++dz) {
          if (std::max(std::abs(dx), std::abs(dz)) != r) continue;  // the ring only
          const auto it = grid.find(PackCell(cx + dx, 0, cz + dz));
          if (it == grid.end()) continue;
          for (const Eigen::Vector2d& c : it->second) best = std::min(best, (p - c).norm());
        }
      }
    }
    if (best <= max_m) distance[i] = static_cast<float>(best);
  }
  return distance;
}

nlohmann::json ShareByBand(const std::vector<float>& distance, const std::vector<uint8_t>& flags) {
  std::vector<int64_t> count, set;
  AddToBands(distance, flags, count, set);
  nlohmann::json out = nlohmann::json::array();
  for (size_t b = 0; b < count.size(); ++b) {
    out.push_back({{"min_m", kMeshBandEdgesM[b]},
                   {"max_m", kMeshBandEdgesM[b + 1]},
                   {"count", count[b]},
                   {"share_pct", count[b] > 0 ? 100.0 * set[b] / count[b] : 0.0}});
  }
  return out;
}

MeshAccuracy EvaluateMesh(const TriangleMesh& estimate, const TriangleMesh& reference,
                          const std::vector<Eigen::Vector3f>& visible_surface, double threshold_m,
                          const std::vector<Eigen::Vector3d>& camera_centres) {
  MeshAccuracy m;
  m.threshold_m = threshold_m;
  m.vertices = static_cast<int64_t>(estimate.num_vertices());
  const std::vector<uint8_t> accurate = Within(estimate.vertices, reference, threshold_m);
  m.accuracy_pct = SharePct(accurate);
  m.surface_samples = static_cast<int64_t>(visible_surface.size());
  const std::vector<uint8_t> complete = Within(visible_surface, estimate, threshold_m);
  m.completeness_pct = SharePct(complete);
  if (camera_centres.empty()) return m;
  const double far = kMeshBandEdgesM.back();
  std::vector<int64_t> vertices, accurate_in, samples, complete_in;
  AddToBands(DistanceToPath(estimate.vertices, camera_centres, far), accurate, vertices,
             accurate_in);
  AddToBands(DistanceToPath(visible_surface, camera_centres, far), complete, samples, complete_in);
  for (size_t b = 0; b + 1 < kMeshBandEdgesM.size(); ++b) {
    m.bands.push_back(
        {.min_m = kMeshBandEdgesM[b],
         .max_m = kMeshBandEdgesM[b + 1],
         .vertices = vertices[b],
         .accuracy_pct = vertices[b] > 0 ? 100.0 * accurate_in[b] / vertices[b] : 0,
         .surface_samples = samples[b],
         .completeness_pct = samples[b] > 0 ? 100.0 * complete_in[b] / samples[b] : 0});
  }
  return m;
}

}  // namespace semap
