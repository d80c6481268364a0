#include "ui/workspace/ground_map_layer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/error.h"

namespace semap::ui {
namespace fs = std::filesystem;

namespace {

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
  GroundMapLayer layer;
  layer.map_ = ReadGroundMap(dir, kMaxTextureCells);
  layer.colors_ = WithTransparentVoid(layer.map_.colors, layer.map_.labels);
  const fs::path truth = dir / "top_down_truth.png";
  if (fs::exists(truth)) {
    const cv::Mat colors = ReadImage(truth);
    if (colors.size() == layer.map_.colors.size()) {
      layer.truth_colors_ = WithTransparentVoid(colors, layer.map_.labels);
    }  // else: the map is drawn from its overview, at another size
  }
  layer.ground_ = GroundHeight(world_from_cam, layer.map_.camera_height_m);
  return layer;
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
