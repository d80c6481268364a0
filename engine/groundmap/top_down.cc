#include "groundmap/top_down.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "eval/label_metrics.h"
#include "eval/mesh_metrics.h"

namespace semap {
namespace {

std::vector<std::uint8_t> Table(const LabelSet& labels, const std::vector<std::string>& names) {
  std::vector<std::uint8_t> table(256, 0);
  for (const std::string& name : names) {
    const std::optional<std::uint8_t> id = labels.IdOf(name);
    if (!id) throw Error("groundmap: top-down class '" + name + "' is not in " + labels.name());
    table[*id] = 1;
  }
  return table;
}

}  // namespace

std::uint8_t TopDownTruth::Label(std::int64_t cx, std::int64_t cz) const {
  const CellInTile cell = FindCell(cx, cz, tile_cells);
  const auto it = tiles.find(cell.key);
  return it == tiles.end() ? kNone : it->second[cell.index];
}

TopDownTruth RenderTopDown(const TriangleMesh& world, const GroundMapSolution& solution) {
  if (world.face_labels.size() != world.num_faces()) {
    throw Error("groundmap: the world mesh has no face labels to judge the map from above");
  }
  TopDownTruth truth;
  truth.tile_cells = solution.tile_cells;
  truth.cell_m = solution.cell_m;
  const int t = solution.tile_cells;
  const double cell = solution.cell_m;
  // Per tile, the label and height (up is -y) of the highest face over each cell centre.
  std::map<TileKey, std::vector<float>> heights;
  for (const auto& [key, tile] : solution.tiles) {
    truth.tiles[key].assign(static_cast<std::size_t>(t) * t, TopDownTruth::kNone);
    heights[key].assign(static_cast<std::size_t>(t) * t, -std::numeric_limits<float>::infinity());
  }
  for (std::size_t f = 0; f < world.num_faces(); ++f) {
    const Eigen::Vector3i& face = world.faces[f];
    const Eigen::Vector3f& a = world.vertices[face[0]];
    const Eigen::Vector3f& b = world.vertices[face[1]];
    const Eigen::Vector3f& c = world.vertices[face[2]];
    // Barycentric coordinates on the x-z plane.
    const double area = (b.x() - a.x()) * (c.z() - a.z()) - (c.x() - a.x()) * (b.z() - a.z());
    if (std::abs(area) < 1e-9) continue;  // vertical: seen edge-on from above
    const double x0 = std::min({a.x(), b.x(), c.x()}), x1 = std::max({a.x(), b.x(), c.x()});
    const double z0 = std::min({a.z(), b.z(), c.z()}), z1 = std::max({a.z(), b.z(), c.z()});
    // Cells whose centre (i + 0.5) * cell lies in the box.
    const auto i0 = static_cast<std::int64_t>(std::ceil(x0 / cell - 0.5));
    const auto i1 = static_cast<std::int64_t>(std::floor(x1 / cell - 0.5));
    const auto j0 = static_cast<std::int64_t>(std::ceil(z0 / cell - 0.5));
    const auto j1 = static_cast<std::int64_t>(std::floor(z1 / cell - 0.5));
    for (std::int64_t j = j0; j <= j1; ++j) {
      const double z = (j + 0.5) * cell;
      for (std::int64_t i = i0; i <= i1; ++i) {
        const double x = (i + 0.5) * cell;
        const double wb = ((x - a.x()) * (c.z() - a.z()) - (c.x() - a.x()) * (z - a.z())) / area;
        const double wc = ((b.x() - a.x()) * (z - a.z()) - (x - a.x()) * (b.z() - a.z())) / area;
        const double wa = 1 - wb - wc;
        if (wa < -1e-9 || wb < -1e-9 || wc < -1e-9) continue;
        const CellInTile at = FindCell(i, j, t);
        const auto it = heights.find(at.key);
        if (it == heights.end()) continue;  // outside the map
        const std::size_t k = at.index;
        const auto up = static_cast<float>(-(wa * a.y() + wb * b.y() + wc * c.y()));
        if (up > it->second[k]) {
          it->second[k] = up;
          truth.tiles[at.key][k] = world.face_labels[f];
        }
      }
    }
  }
  return truth;
}

nlohmann::json EvaluateTopDown(const GroundMapSolution& solution, const TopDownTruth& truth,
                               const LabelSet& labels, const TopDownOptions& options,
                               const std::vector<Eigen::Vector3d>& path) {
  const std::vector<std::uint8_t> excluded = Table(labels, options.excluded);
  const std::vector<std::uint8_t> open = Table(labels, options.open_ground);
  const std::optional<std::uint8_t> vehicle = labels.IdOf(options.vehicle);
  if (!vehicle) throw Error("groundmap: no class '" + options.vehicle + "' in " + labels.name());
  if (!labels.has_void()) throw Error("groundmap: top-down scoring needs a void label");
  ConfusionMatrix after(labels), before(labels);
  std::int64_t scored = 0, excluded_cells = 0, shadows = 0;
  const int t = solution.tile_cells;
  std::vector<Eigen::Vector3f> centres;  // of the scored cells, for the bands
  std::vector<std::uint8_t> right;
  for (const auto& [key, tile] : solution.tiles) {
    const auto it = truth.tiles.find(key);
    if (it == truth.tiles.end()) continue;
    // One row of the tile per image: the confusion matrix counts cells like pixels.
    cv::Mat gt(1, t * t, CV_8UC1, cv::Scalar(labels.void_id()));
    cv::Mat crf = gt.clone(), unary = gt.clone();
    for (int i = 0; i < t * t; ++i) {
      const std::uint8_t g = it->second[i], p = tile.crf[i];
      if (p == GroundMapSolution::kUnobserved || g == TopDownTruth::kNone ||
          g >= labels.num_classes()) {
        continue;
      }
      if (excluded[g]) {
        ++excluded_cells;
        continue;
      }
      ++scored;
      gt.at<std::uint8_t>(0, i) = g;
      crf.at<std::uint8_t>(0, i) = p;
      unary.at<std::uint8_t>(0, i) = tile.unary[i];
      shadows += p == *vehicle && open[g];
      if (!path.empty()) {
        const double cx = std::int64_t{key.x} * t + i % t, cz = std::int64_t{key.z} * t + i / t;
        centres.emplace_back((cx + 0.5) * solution.cell_m, 0, (cz + 0.5) * solution.cell_m);
        right.push_back(p == g ? 1 : 0);
      }
    }
    const std::string name = std::to_string(key.x) + "_" + std::to_string(key.z);
    after.Add(gt, crf, name);
    before.Add(gt, unary, name);
  }
  nlohmann::json j;
  j["scored_cells"] = scored;
  j["excluded_cells"] = excluded_cells;
  j["excluded_classes"] = options.excluded;
  j["accuracy"] = after.Summary().global_accuracy;
  j["accuracy_before_crf"] = before.Summary().global_accuracy;
  std::int64_t mapped = 0, standing = 0;
  for (int g = 0; g < labels.num_classes(); ++g) {
    mapped += after.count(g, *vehicle);
    standing += after.count(*vehicle, g);
  }
  standing += after.count(*vehicle, labels.num_classes());
  j["vehicle_cells_mapped"] = mapped;
  j["vehicle_cells_true"] = standing;
  j["shadow_share"] = scored > 0 ? static_cast<double>(shadows) / scored : 0.0;
  for (const ClassLabelMetrics& m : after.PerClass()) {
    j["recall"][m.name] = m.recall ? nlohmann::json(*m.recall) : nlohmann::json(nullptr);
    j["iou"][m.name] = m.iou ? nlohmann::json(*m.iou) : nlohmann::json(nullptr);
  }
  j["vehicle_iou"] = j["iou"][options.vehicle];
  j["confusion"] = after.ToJson();
  if (path.empty()) return j;
  j["bands"] = ShareByBand(DistanceToPath(centres, path, kMeshBandEdgesM.back()), right);
  return j;
}

}  // namespace semap
