#include "groundmap/groundmap_file.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/image_io.h"
#include "io/json_fields.h"
#include "io/label_image.h"
#include "io/project.h"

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
           key, tile, i);
      }
    }
  }
}

double Number(const nlohmann::json& j, const char* key, const fs::path& source) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number()) {
    throw Error(source, std::string("\"") + key + "\" is missing or not a number");
  }
  return it->get<double>();
}

double CameraHeight(const fs::path& dir, const nlohmann::json& map) {
  const fs::path summary = dir / project_files::kSummary;
  if (fs::exists(summary)) {
    const nlohmann::json s = json::ReadFile(summary);
    if (s.contains("mean_height_m") && s["mean_height_m"].is_number() &&
        s["mean_height_m"].get<double>() > 0) {
      return s["mean_height_m"].get<double>();
    }
  }
  if (map.contains("options") && map["options"].is_object() &&
      map["options"].contains("camera_height_m") && map["options"]["camera_height_m"].is_number()) {
    return map["options"]["camera_height_m"].get<double>();
  }
  return 1.65;  // the map stage's default
}

cv::Mat ReadSized(const fs::path& path, int type, cv::Size size) {
  cv::Mat image = ReadImage(path);
  if (image.type() != type || image.size() != size) {
    throw Error(path, "is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                          " with " + std::to_string(image.channels()) +
                          " channels; map.json expects " + std::to_string(size.width) + "x" +
                          std::to_string(size.height) + " with " + std::to_string(CV_MAT_CN(type)));
  }
  return image;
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
    WriteTextFileAtomically(out_dir / project_files::kGroundMap, j.dump(2) + "\n");
    return {project_files::kGroundMap};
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
    ForEachCell(solution, box, 1,
                [&](int c, int r, const TileKey&, const TileLabels& tile, std::size_t i) {
                  ids.at<uint8_t>(r, c) = tile.crf[i];
                  unary.at<uint8_t>(r, c) = tile.unary[i];
                  confidence.at<uint8_t>(r, c) = tile.confidence[i];
                });
    WriteImage(out_dir / groundmap_files::kMapImage, ColorizeLabels(ids, labels));
    WriteTextFileAtomically(out_dir / "map.pgw", WorldFile(s, centre_x, centre_z));
    WriteImage(out_dir / "map_labels.png", ids);
    WriteImage(out_dir / "map_unary.png", ColorizeLabels(unary, labels));
    WriteImage(out_dir / "confidence.png", confidence);
    outputs.insert(outputs.end(), {groundmap_files::kMapImage, "map.pgw", "map_labels.png",
                                   "map_unary.png", "confidence.png"});
  }
  const int factor = static_cast<int>(std::max<std::int64_t>(
      1, (std::max(box.width(), box.height()) + overview_max_side - 1) / overview_max_side));
  const cv::Size overview_size(static_cast<int>((box.width() + factor - 1) / factor),
                               static_cast<int>((box.height() + factor - 1) / factor));
  cv::Mat overview(overview_size, CV_8UC1, cv::Scalar(GroundMapSolution::kUnobserved));
  // Each overview pixel shows the first observed cell of its block (subsampling, not a vote).
  ForEachCell(solution, box, factor,
              [&](int c, int r, const TileKey&, const TileLabels& tile, std::size_t i) {
                uint8_t& o = overview.at<uint8_t>(r, c);
                if (o == GroundMapSolution::kUnobserved) o = tile.crf[i];
              });
  WriteImage(out_dir / "overview.png", ColorizeLabels(overview, labels));
  outputs.push_back("overview.png");
  j["overview_factor"] = factor;
  WriteTextFileAtomically(out_dir / project_files::kGroundMap, j.dump(2) + "\n");
  outputs.push_back(project_files::kGroundMap);
  return outputs;
}

std::string WriteTopDownTruth(const GroundMapSolution& solution, const TopDownTruth& truth,
                              const LabelSet& labels, const fs::path& out_dir) {
  const CellBox box = ObservedBox(solution);
  if (box.empty()) throw Error(out_dir, "the map observed no cell: no truth to draw");
  cv::Mat ids(static_cast<int>(box.height()), static_cast<int>(box.width()), CV_8UC1,
              cv::Scalar(GroundMapSolution::kUnobserved));
  ForEachCell(
      solution, box, 1, [&](int c, int r, const TileKey& key, const TileLabels&, std::size_t i) {
        const std::uint8_t g = truth.tiles.at(key)[i];
        ids.at<uint8_t>(r, c) = g == TopDownTruth::kNone ? GroundMapSolution::kUnobserved : g;
      });
  WriteImage(out_dir / groundmap_files::kTopDownTruth, ColorizeLabels(ids, labels));
  return groundmap_files::kTopDownTruth;
}

Eigen::Vector2d MapGeoreference::PixelCentre(int col, int row) const {
  return {origin_x + (col + 0.5) * pixel_m, origin_z - (row + 0.5) * pixel_m};
}

std::optional<Eigen::Vector2i> MapGeoreference::PixelAt(double x, double z) const {
  const double col = std::floor((x - origin_x) / pixel_m);
  const double row = std::floor((origin_z - z) / pixel_m);
  if (!(col >= 0 && col < width && row >= 0 && row < height)) return std::nullopt;
  return Eigen::Vector2i(static_cast<int>(col), static_cast<int>(row));
}

MapGeoreference MapGeoreference::Coarsened(int factor) const {
  MapGeoreference g = *this;
  g.pixel_m = pixel_m * factor;
  g.width = (width + factor - 1) / factor;
  g.height = (height + factor - 1) / factor;
  return g;
}

MapGeoreference ReadWorldFile(const fs::path& path, int width, int height) {
  std::istringstream in(ReadFileBytes(path));
  double a = 0, d = 0, b = 0, e = 0, c = 0, f = 0;
  if (!(in >> a >> d >> b >> e >> c >> f)) throw Error(path, "is not a world file (six numbers)");
  if (d != 0 || b != 0) throw Error(path, "is a rotated world file; the map is never rotated");
  if (!(a > 0) || std::abs(a + e) > 1e-9 * a) {
    throw Error(path, "does not describe square north-up pixels (A > 0, E = -A)");
  }
  MapGeoreference g;
  g.pixel_m = a;
  g.origin_x = c - 0.5 * a;  // C, F are the centre of the top-left pixel
  g.origin_z = f + 0.5 * a;
  g.width = width;
  g.height = height;
  return g;
}

std::optional<MapCell> GroundMapFile::CellAt(double x, double z) const {
  const auto pixel = cells.PixelAt(x, z);
  if (!pixel) return std::nullopt;
  MapCell cell;
  cell.pixel = *pixel;
  cell.centre_xz = cells.PixelCentre(pixel->x(), pixel->y());
  cell.label = cell_labels.at<uint8_t>(pixel->y(), pixel->x());
  if (!confidence.empty() && cell.label != GroundMapSolution::kUnobserved) {
    cell.confidence = confidence.at<uint8_t>(pixel->y(), pixel->x()) / 255.0;
  }
  return cell;
}

GroundMapFile ReadGroundMap(const fs::path& dir, std::int64_t max_color_cells) {
  const fs::path json_path = dir / project_files::kGroundMap;
  if (!fs::exists(json_path)) throw Error(json_path, "does not exist");
  const nlohmann::json j = json::ReadFile(json_path);
  if (!json::Has(j, "format", "semap-groundmap")) {
    throw Error(json_path, "is not a Semap ground map (format is not \"semap-groundmap\")");
  }
  if (!json::Has(j, "version", 1)) {
    throw Error(json_path, "is ground map version " + j.value("version", nlohmann::json()).dump() +
                               "; this Semap reads version 1");
  }
  GroundMapFile map;
  map.dir = dir;
  const std::string label_set = json::StringOr(j, "label_set", "", json_path.string());
  map.labels = LabelSet::Load(label_set.empty() ? "road13" : label_set);
  map.camera_height_m = CameraHeight(dir, j);
  MapGeoreference& cells = map.cells;
  cells.pixel_m = Number(j, "cell_m", json_path);
  cells.width = static_cast<int>(Number(j, "width", json_path));
  cells.height = static_cast<int>(Number(j, "height", json_path));
  if (cells.width <= 0 || cells.height <= 0) throw Error(json_path, "the map has no observed cell");
  if (!j.contains("origin_xz_m") || !j["origin_xz_m"].is_array() || j["origin_xz_m"].size() != 2 ||
      !j["origin_xz_m"][0].is_number() || !j["origin_xz_m"][1].is_number()) {
    throw Error(json_path, "\"origin_xz_m\" must be an array of 2 numbers");
  }
  cells.origin_x = j["origin_xz_m"][0].get<double>();
  cells.origin_z = j["origin_xz_m"][1].get<double>();
  const cv::Size full(cells.width, cells.height);

  const fs::path world_file = dir / "map.pgw";
  if (fs::exists(world_file)) {
    const MapGeoreference w = ReadWorldFile(world_file, cells.width, cells.height);
    // Both are printed with 10 decimals; a millimetre apart is another grid.
    if (std::abs(w.pixel_m - cells.pixel_m) > 1e-6 ||
        std::abs(w.origin_x - cells.origin_x) > 1e-3 ||
        std::abs(w.origin_z - cells.origin_z) > 1e-3) {
      throw Error(world_file, "disagrees with map.json on the map's position or cell size");
    }
  }
  const bool full_resolution =
      j.value("full_resolution", false) && fs::exists(dir / groundmap_files::kMapImage);
  const std::int64_t num_cells = std::int64_t{cells.width} * cells.height;
  if (full_resolution && num_cells <= max_color_cells) {
    map.colors = ReadSized(dir / groundmap_files::kMapImage, CV_8UC3, full);
    map.color_grid = cells;
  } else {
    const int factor = static_cast<int>(Number(j, "overview_factor", json_path));
    if (factor < 1) throw Error(json_path, "\"overview_factor\" must be at least 1");
    map.color_grid = cells.Coarsened(factor);
    map.colors =
        ReadSized(dir / "overview.png", CV_8UC3, {map.color_grid.width, map.color_grid.height});
  }
  if (full_resolution && fs::exists(dir / "map_labels.png")) {
    map.cell_labels = ReadSized(dir / "map_labels.png", CV_8UC1, full);
    if (fs::exists(dir / "confidence.png")) {
      map.confidence = ReadSized(dir / "confidence.png", CV_8UC1, full);
    }
  } else {
    // Only the overview: its palette colours are the classes, at its coarser grid; the void
    // colour marks cells never observed.
    map.cell_labels =
        LabelsFromColors(map.colors, map.labels, UnknownColor::kVoid, dir / "overview.png");
    const Rgb v = map.labels.has_void() ? map.labels.at(map.labels.void_id()).color : Rgb{0, 0, 0};
    const cv::Vec3b void_bgr(v[2], v[1], v[0]);
    for (int r = 0; r < map.colors.rows; ++r) {
      for (int c = 0; c < map.colors.cols; ++c) {
        if (map.colors.at<cv::Vec3b>(r, c) == void_bgr) {
          map.cell_labels.at<uint8_t>(r, c) = GroundMapSolution::kUnobserved;
        }
      }
    }
    map.cells = map.color_grid;
  }
  return map;
}

}  // namespace semap
