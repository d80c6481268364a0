#include "segmentation/superpixels.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "core/error.h"

namespace semap {
namespace {

struct Centre {
  float l, a, b, x, y;
};

// Relabels the connected components of `labels` (4-connectivity); a component smaller than
// `min_size` joins the component met just before it in scan order (SLIC's EnforceConnectivity),
// so that every id is one connected region.
int EnforceConnectivity(cv::Mat& labels, int min_size) {
  const int w = labels.cols, h = labels.rows;
  cv::Mat out(labels.size(), CV_32SC1, cv::Scalar(-1));
  std::vector<int> queue;
  queue.reserve(static_cast<std::size_t>(w) * h);
  const int dx[4] = {-1, 1, 0, 0}, dy[4] = {0, 0, -1, 1};
  int next = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (out.at<int>(y, x) >= 0) continue;
      // The label of an already relabelled 4-neighbour, the merge target of a small component.
      int adjacent = next > 0 ? next - 1 : 0;
      for (int k = 0; k < 4; ++k) {
        const int nx = x + dx[k], ny = y + dy[k];
        if (nx >= 0 && nx < w && ny >= 0 && ny < h && out.at<int>(ny, nx) >= 0) {
          adjacent = out.at<int>(ny, nx);
        }
      }
      const int original = labels.at<int>(y, x);
      queue.clear();
      queue.push_back(y * w + x);
      out.at<int>(y, x) = next;
      for (std::size_t q = 0; q < queue.size(); ++q) {
        const int px = queue[q] % w, py = queue[q] / w;
        for (int k = 0; k < 4; ++k) {
          const int nx = px + dx[k], ny = py + dy[k];
          if (nx < 0 || nx >= w || ny < 0 || ny >= h) continue;
          if (out.at<int>(ny, nx) >= 0 || labels.at<int>(ny, nx) != original) continue;
          out.at<int>(ny, nx) = next;
          queue.push_back(ny * w + nx);
        }
      }
      if (static_cast<int>(queue.size()) < min_size && next > 0) {
        for (int p : queue) out.at<int>(p / w, p % w) = adjacent;
      } else {
        ++next;
      }
    }
  }
  labels = out;
  return next;
}

struct DisjointSets {
  std::vector<int> parent;
  explicit DisjointSets(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int Find(int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  }
  void Join(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// Renumbers the roots of `sets` to 0..count-1 into `ids`; returns count.
int CompactIds(DisjointSets& sets, cv::Mat& ids) {
  std::vector<int> compact(sets.parent.size(), -1);
  int count = 0;
  auto* out = ids.ptr<int>();
  for (std::size_t p = 0; p < sets.parent.size(); ++p) {
    const int root = sets.Find(static_cast<int>(p));
    if (compact[root] < 0) compact[root] = count++;
    out[p] = compact[root];
  }
  return count;
}

}  // namespace

void SuperpixelOptions::Check() const {
  if (region_size_px < 4) throw Error("superpixel region size must be >= 4 pixels");
  if (downsample < 1 || downsample > 8) throw Error("superpixel downsample must be in [1, 8]");
  if (iterations < 1 || iterations > 20) throw Error("SLIC iterations must be in [1, 20]");
  if (!(compactness > 0)) throw Error("SLIC compactness must be > 0");
}

Superpixels ComputeSuperpixels(const cv::Mat& bgr, const SuperpixelOptions& options) {
  options.Check();
  if (bgr.type() != CV_8UC3) throw Error("superpixels need a BGR 8-bit colour image");
  if (bgr.cols < options.region_size_px || bgr.rows < options.region_size_px) {
    throw Error("image smaller than one superpixel region");
  }
  cv::Mat small;
  if (options.downsample > 1) {
    cv::resize(bgr, small,
               cv::Size(std::max(1, bgr.cols / options.downsample),
                        std::max(1, bgr.rows / options.downsample)),
               0, 0, cv::INTER_AREA);
  } else {
    small = bgr;
  }
  cv::Mat lab;
  cv::cvtColor(small, lab, cv::COLOR_BGR2Lab);
  const int w = lab.cols, h = lab.rows;
  const int step = std::max(2, options.region_size_px / options.downsample);

  std::vector<Centre> centres;
  for (int y = step / 2; y < h; y += step) {
    for (int x = step / 2; x < w; x += step) {
      const cv::Vec3b& p = lab.at<cv::Vec3b>(y, x);
      centres.push_back({float(p[0]), float(p[1]), float(p[2]), float(x), float(y)});
    }
  }
  if (centres.empty()) centres.push_back({0, 0, 0, w / 2.0F, h / 2.0F});

  cv::Mat labels(h, w, CV_32SC1, cv::Scalar(0));
  cv::Mat dist(h, w, CV_32FC1);
  const float spatial = (options.compactness / step) * (options.compactness / step);
  std::vector<double> sums;
  for (int it = 0; it < options.iterations; ++it) {
    dist.setTo(std::numeric_limits<float>::max());
    for (int c = 0; c < static_cast<int>(centres.size()); ++c) {
      const Centre& k = centres[c];
      const int x0 = std::max(0, int(k.x) - step), x1 = std::min(w, int(k.x) + step + 1);
      const int y0 = std::max(0, int(k.y) - step), y1 = std::min(h, int(k.y) + step + 1);
      for (int y = y0; y < y1; ++y) {
        const cv::Vec3b* row = lab.ptr<cv::Vec3b>(y);
        float* d_row = dist.ptr<float>(y);
        int* l_row = labels.ptr<int>(y);
        const float dy2 = (y - k.y) * (y - k.y);
        for (int x = x0; x < x1; ++x) {
          const float dl = row[x][0] - k.l, da = row[x][1] - k.a, db = row[x][2] - k.b;
          const float dx = x - k.x;
          const float d = dl * dl + da * da + db * db + spatial * (dx * dx + dy2);
          if (d < d_row[x]) {
            d_row[x] = d;
            l_row[x] = c;
          }
        }
      }
    }
    sums.assign(centres.size() * 6, 0.0);
    for (int y = 0; y < h; ++y) {
      const cv::Vec3b* row = lab.ptr<cv::Vec3b>(y);
      const int* l_row = labels.ptr<int>(y);
      for (int x = 0; x < w; ++x) {
        double* s = &sums[static_cast<std::size_t>(l_row[x]) * 6];
        s[0] += row[x][0];
        s[1] += row[x][1];
        s[2] += row[x][2];
        s[3] += x;
        s[4] += y;
        s[5] += 1;
      }
    }
    for (std::size_t c = 0; c < centres.size(); ++c) {
      const double* s = &sums[c * 6];
      if (s[5] == 0) continue;
      centres[c] = {float(s[0] / s[5]), float(s[1] / s[5]), float(s[2] / s[5]), float(s[3] / s[5]),
                    float(s[4] / s[5])};
    }
  }
  Superpixels result;
  result.count = EnforceConnectivity(labels, std::max(1, step * step / 4));
  if (options.downsample > 1) {
    cv::resize(labels, result.labels, bgr.size(), 0, 0, cv::INTER_NEAREST);
  } else {
    result.labels = labels;
  }
  return result;
}

cv::Mat MeanShiftSegments(const cv::Mat& bgr, const MeanShiftParams& params, int* count) {
  SEMAP_CHECK(bgr.type() == CV_8UC3 && !bgr.empty()) << "mean-shift segmentation needs BGR8";
  if (params.scale != 1.0) {
    cv::Mat small;
    cv::resize(bgr, small, cv::Size(), params.scale, params.scale, cv::INTER_AREA);
    MeanShiftParams scaled = params;
    scaled.scale = 1.0;
    scaled.spatial_radius = std::max(1.0, params.spatial_radius * params.scale);
    scaled.min_segment_pixels =
        std::max(1, static_cast<int>(params.min_segment_pixels * params.scale * params.scale));
    cv::Mat ids;
    cv::resize(MeanShiftSegments(small, scaled, count), ids, bgr.size(), 0, 0, cv::INTER_NEAREST);
    return ids;
  }
  cv::Mat filtered;
  cv::pyrMeanShiftFiltering(bgr, filtered, params.spatial_radius, params.colour_radius, 1);
  const int w = bgr.cols;
  const int h = bgr.rows;
  const int join = static_cast<int>(params.colour_radius * params.colour_radius * 0.25);
  DisjointSets sets(w * h);
  for (int y = 0; y < h; ++y) {
    const auto* row = filtered.ptr<cv::Vec3b>(y);
    const auto* below = y + 1 < h ? filtered.ptr<cv::Vec3b>(y + 1) : nullptr;
    for (int x = 0; x < w; ++x) {
      if (x + 1 < w && ColourDistanceSquared(row[x], row[x + 1]) <= join) {
        sets.Join(y * w + x, y * w + x + 1);
      }
      if (below != nullptr && ColourDistanceSquared(row[x], below[x]) <= join) {
        sets.Join(y * w + x, (y + 1) * w + x);
      }
    }
  }
  cv::Mat ids(h, w, CV_32SC1);
  int segments = CompactIds(sets, ids);

  // Small regions join the neighbour of most similar mean colour; a few passes, since two small
  // neighbours may merge into one that is still small.
  for (int pass = 0; pass < 3; ++pass) {
    std::vector<int> size(segments, 0);
    std::vector<cv::Vec3d> mean(segments, cv::Vec3d(0, 0, 0));
    const auto* id = ids.ptr<int>();
    for (int p = 0; p < w * h; ++p) {
      ++size[id[p]];
      const cv::Vec3b c = filtered.at<cv::Vec3b>(p / w, p % w);
      mean[id[p]] += cv::Vec3d(c[0], c[1], c[2]);
    }
    bool any_small = false;
    for (int s = 0; s < segments; ++s) {
      mean[s] /= std::max(size[s], 1);
      any_small = any_small || size[s] < params.min_segment_pixels;
    }
    if (!any_small) break;
    std::vector<int> best(segments, -1);
    std::vector<double> best_distance(segments, 1e30);
    auto consider = [&](int a, int b) {
      if (a == b) return;
      const double d = cv::norm(mean[a] - mean[b], cv::NORM_L2SQR);
      if (size[a] < params.min_segment_pixels && d < best_distance[a]) {
        best_distance[a] = d;
        best[a] = b;
      }
      if (size[b] < params.min_segment_pixels && d < best_distance[b]) {
        best_distance[b] = d;
        best[b] = a;
      }
    };
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const int p = y * w + x;
        if (x + 1 < w) consider(id[p], id[p + 1]);
        if (y + 1 < h) consider(id[p], id[p + w]);
      }
    }
    DisjointSets merge(segments);
    for (int s = 0; s < segments; ++s) {
      if (best[s] >= 0) merge.Join(s, best[s]);
    }
    std::vector<int> compact(segments, -1);
    int merged = 0;
    for (int s = 0; s < segments; ++s) {
      const int root = merge.Find(s);
      if (compact[root] < 0) compact[root] = merged++;
    }
    auto* out = ids.ptr<int>();
    for (int p = 0; p < w * h; ++p) out[p] = compact[merge.Find(out[p])];
    segments = merged;
  }
  if (count != nullptr) *count = segments;
  return ids;
}

}  // namespace semap
