#include "edit/label_tools.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace semap {

namespace {

void SortUnique(PixelSet& pixels) {
  std::sort(pixels.begin(), pixels.end());
  pixels.erase(std::unique(pixels.begin(), pixels.end()), pixels.end());
}

// Squared distance of point (x, y) to the segment a-b.
double SegmentDistance2(double x, double y, const cv::Point2d& a, const cv::Point2d& b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double length2 = dx * dx + dy * dy;
  double t = length2 > 0 ? ((x - a.x) * dx + (y - a.y) * dy) / length2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const double ex = a.x + t * dx - x, ey = a.y + t * dy - y;
  return ex * ex + ey * ey;
}

int Floor(double v) { return static_cast<int>(std::floor(v)); }
int Ceil(double v) { return static_cast<int>(std::ceil(v)); }

}  // namespace

PixelSet BrushPixels(cv::Size size, cv::Point2d from, cv::Point2d to, double radius) {
  PixelSet pixels;
  if (!(radius >= 0) || !std::isfinite(from.x + from.y + to.x + to.y)) return pixels;
  const int x0 = std::max(0, Ceil(std::min(from.x, to.x) - radius));
  const int x1 = std::min(size.width - 1, Floor(std::max(from.x, to.x) + radius));
  const int y0 = std::max(0, Ceil(std::min(from.y, to.y) - radius));
  const int y1 = std::min(size.height - 1, Floor(std::max(from.y, to.y) + radius));
  const double r2 = radius * radius;
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      if (SegmentDistance2(x, y, from, to) <= r2) pixels.push_back(y * size.width + x);
    }
  }
  return pixels;  // rows, then columns: already ascending
}

PixelSet StrokePixels(cv::Size size, const std::vector<cv::Point2d>& points, double radius) {
  if (points.empty()) return {};
  if (points.size() == 1) return BrushPixels(size, points[0], points[0], radius);
  PixelSet pixels;
  for (size_t i = 1; i < points.size(); ++i) {
    const PixelSet segment = BrushPixels(size, points[i - 1], points[i], radius);
    pixels.insert(pixels.end(), segment.begin(), segment.end());
  }
  SortUnique(pixels);
  return pixels;
}

PixelSet PolygonPixels(cv::Size size, const std::vector<cv::Point2d>& vertices) {
  PixelSet pixels;
  const size_t n = vertices.size();
  if (n < 3) return pixels;
  double min_y = vertices[0].y, max_y = vertices[0].y;
  for (const cv::Point2d& v : vertices) {
    if (!std::isfinite(v.x + v.y)) return pixels;
    min_y = std::min(min_y, v.y);
    max_y = std::max(max_y, v.y);
  }
  const int y0 = std::max(0, Ceil(min_y));
  const int y1 = std::min(size.height - 1, Ceil(max_y) - 1);
  std::vector<double> crossings;
  for (int y = y0; y <= y1; ++y) {
    crossings.clear();
    for (size_t i = 0; i < n; ++i) {
      const cv::Point2d& a = vertices[i];
      const cv::Point2d& b = vertices[(i + 1) % n];
      const double lo = std::min(a.y, b.y), hi = std::max(a.y, b.y);
      if (!(lo <= y && y < hi)) continue;  // half-open: horizontal edges never count
      crossings.push_back(a.x + (y - a.y) * (b.x - a.x) / (b.y - a.y));
    }
    std::sort(crossings.begin(), crossings.end());
    for (size_t k = 0; k + 1 < crossings.size(); k += 2) {
      // Centres x with left <= x < right.
      const int xa = std::max(0, Ceil(crossings[k]));
      const int xb = std::min(size.width - 1, Ceil(crossings[k + 1]) - 1);
      for (int x = xa; x <= xb; ++x) pixels.push_back(y * size.width + x);
    }
  }
  SortUnique(pixels);  // self-intersecting polygons may repeat a span's ends
  return pixels;
}

PixelSet FloodPixels(const cv::Mat& labels, cv::Point seed) {
  SEMAP_CHECK(labels.type() == CV_8UC1 || labels.type() == CV_16UC1);
  PixelSet pixels;
  if (seed.x < 0 || seed.y < 0 || seed.x >= labels.cols || seed.y >= labels.rows) return pixels;
  const int w = labels.cols, h = labels.rows;
  auto value = [&](int x, int y) {
    return labels.type() == CV_8UC1 ? int{labels.at<std::uint8_t>(y, x)}
                                    : int{labels.at<std::uint16_t>(y, x)};
  };
  const int target = value(seed.x, seed.y);
  std::vector<std::uint8_t> seen(static_cast<size_t>(w) * h, 0);
  // Scanline fill: each popped seed grows into a whole run of its row.
  std::vector<cv::Point> stack = {seed};
  while (!stack.empty()) {
    const cv::Point p = stack.back();
    stack.pop_back();
    if (seen[p.y * w + p.x] || value(p.x, p.y) != target) continue;
    int left = p.x, right = p.x;
    while (left > 0 && !seen[p.y * w + left - 1] && value(left - 1, p.y) == target) --left;
    while (right + 1 < w && !seen[p.y * w + right + 1] && value(right + 1, p.y) == target) ++right;
    for (int x = left; x <= right; ++x) {
      seen[p.y * w + x] = 1;
      for (const int ny : {p.y - 1, p.y + 1}) {
        if (ny >= 0 && ny < h && !seen[ny * w + x] && value(x, ny) == target) {
          stack.push_back({x, ny});
        }
      }
    }
  }
  for (size_t i = 0; i < seen.size(); ++i) {
    if (seen[i]) pixels.push_back(static_cast<std::int32_t>(i));
  }
  return pixels;
}

PixelSet SuperpixelPixels(const cv::Mat& superpixels, const std::vector<cv::Point2d>& points) {
  SEMAP_CHECK(superpixels.type() == CV_32SC1 && superpixels.isContinuous());
  std::vector<int> ids;
  for (const cv::Point2d& p : points) {
    const int x = static_cast<int>(std::lround(p.x)), y = static_cast<int>(std::lround(p.y));
    if (x >= 0 && y >= 0 && x < superpixels.cols && y < superpixels.rows) {
      ids.push_back(superpixels.at<int>(y, x));
    }
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  PixelSet pixels;
  if (ids.empty()) return pixels;
  const int* id = superpixels.ptr<int>();
  const auto n = static_cast<std::int32_t>(superpixels.total());
  for (std::int32_t i = 0; i < n; ++i) {
    if (std::binary_search(ids.begin(), ids.end(), id[i])) pixels.push_back(i);
  }
  return pixels;
}

PixelSet Protect(const PixelSet& pixels, const cv::Mat& labels, const Protection& protection,
                 int void_id) {
  if (protection.mode == Protection::Mode::kNone) return pixels;
  SEMAP_CHECK(labels.type() == CV_8UC1 && labels.isContinuous());
  const int allowed = protection.mode == Protection::Mode::kVoidOnly ? void_id : protection.label;
  const std::uint8_t* data = labels.ptr<std::uint8_t>();
  PixelSet kept;
  kept.reserve(pixels.size());
  for (const std::int32_t p : pixels) {
    if (data[p] == allowed) kept.push_back(p);
  }
  return kept;
}

cv::Mat PixelMask(cv::Size size, const PixelSet& pixels) {
  cv::Mat mask(size, CV_8UC1, cv::Scalar(0));
  for (const std::int32_t p : pixels) {
    if (p >= 0 && p < static_cast<std::int32_t>(mask.total())) mask.data[p] = 255;
  }
  return mask;
}

}  // namespace semap
