#include "ui/ground_map_layer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/label_image.h"

namespace semap::ui {
namespace fs = std::filesystem;

namespace {

nlohmann::json ReadJson(const fs::path& path) {
  try {
    return nlohmann::json::parse(ReadFileBytes(path));
  } catch (const nlohmann::json::parse_error& e) {
    throw Error(path, std::string("not valid JSON: ") + e.what());
  }
}

double Number(const nlohmann::json& j, const char* key, const fs::path& source) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number()) {
    throw Error(source, std::string("\"") + key + "\" is missing or not a number");
  }
  return it->get<double>();
}

// The camera height the map stage projected with: the mean fitted height when it fitted
// planes (summary.json), else the given height of its options.
double CameraHeight(const fs::path& dir, const nlohmann::json& map) {
  const fs::path summary = dir / "summary.json";
  if (fs::exists(summary)) {
    const nlohmann::json s = ReadJson(summary);
    if (s.contains("mean_height_m") && s["mean_height_m"].is_number() &&
        s["mean_height_m"].get<double>() > 0) {
      return s["mean_height_m"].get<double>();
    }
  }
  if (map.contains("options") && map["options"].contains("camera_height_m") &&
      map["options"]["camera_height_m"].is_number()) {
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

// BGR to BGRA, pixels of the void colour (unobserved cells) fully transparent.
cv::Mat WithTransparentVoid(const cv::Mat& bgr, const LabelSet& labels) {
  const Rgb v = labels.has_void() ? labels.at(labels.void_id()).color : Rgb{0, 0, 0};
  const cv::Vec3b void_bgr(v[2], v[1], v[0]);
  cv::Mat bgra;
  cv::cvtColor(bgr, bgra, cv::COLOR_BGR2BGRA);
  for (int r = 0; r < bgr.rows; ++r) {
    const auto* in = bgr.ptr<cv::Vec3b>(r);
    auto* out = bgra.ptr<cv::Vec4b>(r);
    for (int c = 0; c < bgr.cols; ++c) {
      if (in[c] == void_bgr) out[c][3] = 0;
    }
  }
  return bgra;
}

}  // namespace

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

std::vector<MapTile> TileRaster(int width, int height, int max_side) {
  SEMAP_CHECK(max_side > 0) << max_side;
  std::vector<MapTile> tiles;
  for (int row = 0; row < height; row += max_side) {
    for (int col = 0; col < width; col += max_side) {
      tiles.push_back(
          {col, row, std::min(max_side, width - col), std::min(max_side, height - row)});
    }
  }
  return tiles;
}

GroundHeight::GroundHeight(const std::vector<Pose>& world_from_cam, double camera_height_m)
    : default_y_(camera_height_m) {
  // At most ~2000 points: the nearest-point lookup runs for every vertex of the draped map.
  const size_t stride = std::max<size_t>(1, world_from_cam.size() / 2000);
  for (size_t i = 0; i < world_from_cam.size(); i += stride) {
    ground_.push_back(world_from_cam[i] * Vec3(0, camera_height_m, 0));  // camera y points down
  }
}

double GroundHeight::GroundY(double x, double z) const {
  double best = std::numeric_limits<double>::infinity(), y = default_y_;
  for (const Eigen::Vector3d& g : ground_) {
    const double d = (g.x() - x) * (g.x() - x) + (g.z() - z) * (g.z() - z);
    if (d < best) best = d, y = g.y();
  }
  return y;
}

GroundMapLayer GroundMapLayer::Load(const fs::path& dir, const std::vector<Pose>& world_from_cam) {
  const fs::path json_path = dir / "map.json";
  if (!fs::exists(json_path)) throw Error(json_path, "does not exist");
  const nlohmann::json j = ReadJson(json_path);
  if (j.value("format", "") != "semap-groundmap") {
    throw Error(json_path, "is not a Semap ground map (format is not \"semap-groundmap\")");
  }
  if (j.value("version", 0) != 1) {
    throw Error(json_path, "is ground map version " + std::to_string(j.value("version", 0)) +
                               "; this viewer reads version 1");
  }
  GroundMapLayer layer;
  layer.dir_ = dir;
  const std::string label_set = j.value("label_set", "");
  layer.labels_ = LabelSet::Load(label_set.empty() ? "road13" : label_set);
  const LabelSet& labels = layer.labels_;
  layer.camera_height_m_ = CameraHeight(dir, j);
  layer.ground_ = GroundHeight(world_from_cam, layer.camera_height_m_);
  MapGeoreference& cells = layer.cell_grid_;
  cells.pixel_m = Number(j, "cell_m", json_path);
  cells.width = static_cast<int>(Number(j, "width", json_path));
  cells.height = static_cast<int>(Number(j, "height", json_path));
  if (cells.width <= 0 || cells.height <= 0) throw Error(json_path, "the map has no observed cell");
  if (!j.contains("origin_xz_m") || !j["origin_xz_m"].is_array() || j["origin_xz_m"].size() != 2) {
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
  const bool full_resolution = j.value("full_resolution", false) && fs::exists(dir / "map.png");
  const std::int64_t num_cells = std::int64_t{cells.width} * cells.height;
  if (full_resolution && num_cells <= kMaxTextureCells) {
    layer.colors_ = WithTransparentVoid(ReadSized(dir / "map.png", CV_8UC3, full), labels);
    layer.color_grid_ = cells;
  } else {
    const int factor = static_cast<int>(Number(j, "overview_factor", json_path));
    if (factor < 1) throw Error(json_path, "\"overview_factor\" must be at least 1");
    layer.color_grid_ = cells.Coarsened(factor);
    layer.colors_ =
        WithTransparentVoid(ReadSized(dir / "overview.png", CV_8UC3,
                                      {layer.color_grid_.width, layer.color_grid_.height}),
                            labels);
  }
  if (full_resolution && fs::exists(dir / "map_labels.png")) {
    layer.cell_labels_ = ReadSized(dir / "map_labels.png", CV_8UC1, full);
    if (fs::exists(dir / "confidence.png")) {
      layer.confidence_ = ReadSized(dir / "confidence.png", CV_8UC1, full);
    }
  } else {
    // Only the overview: its palette colours are the classes, at its coarser grid.
    cv::Mat bgr;
    cv::cvtColor(layer.colors_, bgr, cv::COLOR_BGRA2BGR);
    layer.cell_labels_ = LabelsFromColors(bgr, labels, UnknownColor::kVoid, dir / "overview.png");
    for (int r = 0; r < bgr.rows; ++r) {
      for (int c = 0; c < bgr.cols; ++c) {
        if (layer.colors_.at<cv::Vec4b>(r, c)[3] == 0) layer.cell_labels_.at<uint8_t>(r, c) = 255;
      }
    }
    layer.cell_grid_ = layer.color_grid_;
  }
  return layer;
}

std::optional<MapCell> GroundMapLayer::CellAt(double x, double z) const {
  const auto pixel = cell_grid_.PixelAt(x, z);
  if (!pixel) return std::nullopt;
  MapCell cell;
  cell.pixel = *pixel;
  cell.centre_xz = cell_grid_.PixelCentre(pixel->x(), pixel->y());
  cell.label = cell_labels_.at<uint8_t>(pixel->y(), pixel->x());
  if (!confidence_.empty() && cell.label != kUnobserved) {
    cell.confidence = confidence_.at<uint8_t>(pixel->y(), pixel->x()) / 255.0;
  }
  return cell;
}

std::string DescribeMapCell(const MapCell& cell, const LabelSet& labels) {
  char text[256];
  std::snprintf(text, sizeof(text), "map cell (%d, %d) at x %.2f, z %.2f: ", cell.pixel.x(),
                cell.pixel.y(), cell.centre_xz.x(), cell.centre_xz.y());
  std::string out = text;
  if (cell.label == GroundMapLayer::kUnobserved) return out + "never observed";
  out += "class " + (labels.IsClass(cell.label) ? labels.at(cell.label).name
                                                : "id " + std::to_string(cell.label));
  if (cell.confidence) {
    std::snprintf(text, sizeof(text), ", confidence %.2f", *cell.confidence);
    out += text;
  }
  return out;
}

}  // namespace semap::ui
