// Writing the labelled map: full-resolution images with their georeference and an overview.
#include <algorithm>
#include <cstdio>
#include <limits>

#include "core/error.h"
#include "groundmap/groundmap_sequence.h"
#include "io/atomic_file.h"
#include "io/image_io.h"
#include "io/label_image.h"

namespace semap {
namespace fs = std::filesystem;
namespace {

struct CellBox {
  std::int64_t x0 = std::numeric_limits<std::int64_t>::max(), z0 = x0;
  std::int64_t x1 = std::numeric_limits<std::int64_t>::min(), z1 = x1;  // exclusive
  bool empty() const { return x1 < x0; }
  std::int64_t width() const { return x1 - x0; }
  std::int64_t height() const { return z1 - z0; }
};

CellBox ObservedBox(const GroundMapSolution& solution) {
  CellBox box;
  const int t = solution.tile_cells;
  for (const auto& [key, tile] : solution.tiles) {
    for (int z = 0; z < t; ++z) {
      for (int x = 0; x < t; ++x) {
        if (tile.crf[x + static_cast<std::size_t>(z) * t] == GroundMapSolution::kUnobserved) {
          continue;
        }
        const std::int64_t cx = std::int64_t{key.x} * t + x, cz = std::int64_t{key.z} * t + z;
        box.x0 = std::min(box.x0, cx);
        box.x1 = std::max(box.x1, cx + 1);
        box.z0 = std::min(box.z0, cz);
        box.z1 = std::max(box.z1, cz + 1);
      }
    }
  }
  return box;
}

// Rows run from north (+z, the box's last cell row) to south, columns from west (-x) to east:
// the map seen from above in a KITTI world frame (y down).
template <typename Fn>
void ForEachCell(const GroundMapSolution& solution, const CellBox& box, int factor, Fn&& fn) {
  const int t = solution.tile_cells;
  for (const auto& [key, tile] : solution.tiles) {
    for (int z = 0; z < t; ++z) {
      for (int x = 0; x < t; ++x) {
        const std::size_t i = x + static_cast<std::size_t>(z) * t;
        if (tile.crf[i] == GroundMapSolution::kUnobserved) continue;
        const std::int64_t cx = std::int64_t{key.x} * t + x, cz = std::int64_t{key.z} * t + z;
        fn(static_cast<int>((cx - box.x0) / factor), static_cast<int>((box.z1 - 1 - cz) / factor),
           tile, i);
      }
    }
  }
}

std::string WorldFile(double cell_m, double centre_x, double centre_z) {
  char text[256];
  std::snprintf(text, sizeof(text), "%.10f\n0.0\n0.0\n%.10f\n%.10f\n%.10f\n", cell_m, -cell_m,
                centre_x, centre_z);
  return text;
}

}  // namespace

std::vector<std::string> WriteGroundMap(const GroundMapSolution& solution, const LabelSet& labels,
                                        const nlohmann::json& metadata,
                                        std::int64_t max_image_cells, int overview_max_side,
                                        const fs::path& out_dir) {
  EnsureWritableDir(out_dir);
  std::vector<std::string> outputs;
  const CellBox box = ObservedBox(solution);
  const double s = solution.cell_m;
  nlohmann::json j = {{"format", "semap-groundmap"},
                      {"version", 1},
                      {"cell_m", s},
                      {"world_frame",
                       "the poses' world frame (KITTI: x right, y down, z forward "
                       "of the first camera)"},
                      {"axes", {{"columns", "+x (east)"}, {"rows", "-z (row 0 is north, +z)"}}},
                      {"unobserved_id", GroundMapSolution::kUnobserved},
                      {"observed_cells", solution.observed_cells},
                      {"tiles", solution.tiles.size()},
                      {"tile_cells", solution.tile_cells}};
  std::vector<std::string> classes;
  for (const Label& label : labels.classes()) classes.push_back(label.name);
  j["classes"] = classes;
  j.update(metadata);
  if (box.empty()) {
    j["width"] = 0;
    j["height"] = 0;
    WriteTextFileAtomically(out_dir / "map.json", j.dump(2) + "\n");
    return {"map.json"};
  }
  // Origin: the north-west corner of the top-left cell, in world x and z.
  j["origin_xz_m"] = {box.x0 * s, box.z1 * s};
  j["width"] = box.width();
  j["height"] = box.height();
  j["extent_m"] = {box.width() * s, box.height() * s};
  const double centre_x = (box.x0 + 0.5) * s, centre_z = (box.z1 - 0.5) * s;

  const bool full = box.width() * box.height() <= max_image_cells;
  j["full_resolution"] = full;
  if (full) {
    const cv::Size size(static_cast<int>(box.width()), static_cast<int>(box.height()));
    cv::Mat ids(size, CV_8UC1, cv::Scalar(GroundMapSolution::kUnobserved));
    cv::Mat unary = ids.clone();
    cv::Mat confidence(size, CV_8UC1, cv::Scalar(0));
    ForEachCell(solution, box, 1, [&](int c, int r, const TileLabels& tile, std::size_t i) {
      ids.at<uint8_t>(r, c) = tile.crf[i];
      unary.at<uint8_t>(r, c) = tile.unary[i];
      confidence.at<uint8_t>(r, c) = tile.confidence[i];
    });
    WriteImage(out_dir / "map.png", ColorizeLabels(ids, labels));
    WriteTextFileAtomically(out_dir / "map.pgw", WorldFile(s, centre_x, centre_z));
    WriteImage(out_dir / "map_labels.png", ids);
    WriteImage(out_dir / "map_unary.png", ColorizeLabels(unary, labels));
    WriteImage(out_dir / "confidence.png", confidence);
    outputs.insert(outputs.end(),
                   {"map.png", "map.pgw", "map_labels.png", "map_unary.png", "confidence.png"});
  }
  const int factor = static_cast<int>(std::max<std::int64_t>(
      1, (std::max(box.width(), box.height()) + overview_max_side - 1) / overview_max_side));
  const cv::Size overview_size(static_cast<int>((box.width() + factor - 1) / factor),
                               static_cast<int>((box.height() + factor - 1) / factor));
  cv::Mat overview(overview_size, CV_8UC1, cv::Scalar(GroundMapSolution::kUnobserved));
  // Each overview pixel shows the first observed cell of its block (subsampling, not a vote).
  ForEachCell(solution, box, factor, [&](int c, int r, const TileLabels& tile, std::size_t i) {
    uint8_t& o = overview.at<uint8_t>(r, c);
    if (o == GroundMapSolution::kUnobserved) o = tile.crf[i];
  });
  WriteImage(out_dir / "overview.png", ColorizeLabels(overview, labels));
  outputs.push_back("overview.png");
  j["overview_factor"] = factor;
  WriteTextFileAtomically(out_dir / "map.json", j.dump(2) + "\n");
  outputs.push_back("map.json");
  return outputs;
}

}  // namespace semap
