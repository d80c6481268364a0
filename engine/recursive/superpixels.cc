#include "recursive/superpixels.h"

#include <algorithm>
#include <limits>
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

}  // namespace semap
