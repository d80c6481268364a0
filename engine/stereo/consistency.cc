#include "stereo/consistency.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/error.h"

namespace semap {

namespace {

void CheckMaps(const PosedDepth& view, const cv::Size& size, const char* what) {
  if (view.depth.type() != CV_32FC1 || view.sigma.type() != CV_32FC1 || view.depth.size() != size ||
      view.sigma.size() != size) {
    throw Error(std::string("depth consistency: the ") + what +
                " depth and sigma maps must be single-channel float of the camera's " +
                std::to_string(size.width) + "x" + std::to_string(size.height));
  }
}

// Centre camera coordinates to a neighbour's, in single precision for the per-pixel loop.
struct Transfer {
  Eigen::Matrix3f r;
  Eigen::Vector3f t;
  float back_z_t;  ///< (R^T t).z: maps a point scaled along the neighbour's ray back to depth
};

}  // namespace

void DepthConsistencyOptions::Check() const {
  auto fail = [](const std::string& m) { throw Error("depth consistency: " + m); };
  if (neighbours < 0 || neighbours > 10) fail("neighbours must be in 0..10");
  if (!(agree_sigma > 0)) fail("agreement tolerance must be > 0 sigmas");
  if (min_agree < 1 || min_agree > 2 * std::max(neighbours, 1)) {
    fail("min agree must be between 1 and the number of neighbours (2 x " +
         std::to_string(neighbours) + ")");
  }
}

ConsistentDepth MakeDepthConsistent(const PosedDepth& centre,
                                    std::span<const PosedDepth> neighbours,
                                    const PinholeCamera& camera,
                                    const DepthConsistencyOptions& options) {
  options.Check();
  const cv::Size size(camera.width, camera.height);
  CheckMaps(centre, size, "centre");
  std::vector<Transfer> transfers;
  for (const PosedDepth& n : neighbours) {
    CheckMaps(n, size, "neighbour");
    const Pose neighbour_from_centre = n.world_from_cam.inverse() * centre.world_from_cam;
    const Eigen::Matrix3d r = neighbour_from_centre.linear();
    const Eigen::Vector3d t = neighbour_from_centre.translation();
    transfers.push_back(
        {r.cast<float>(), t.cast<float>(), static_cast<float>((r.transpose() * t).z())});
  }
  ConsistentDepth out{centre.depth.clone(), centre.sigma.clone()};
  const auto fx = static_cast<float>(camera.fx), fy = static_cast<float>(camera.fy);
  const auto cx = static_cast<float>(camera.cx), cy = static_cast<float>(camera.cy);
  const auto tolerance = static_cast<float>(options.agree_sigma);
  const int min_agree = options.min_agree;
  std::atomic<int64_t> tested_total = 0, dropped_total = 0;
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    int64_t tested_here = 0, dropped_here = 0;
    for (int v = rows.start; v < rows.end; ++v) {
      const float* z_row = centre.depth.ptr<float>(v);
      const float* s_row = centre.sigma.ptr<float>(v);
      float* z_out = out.depth.ptr<float>(v);
      float* s_out = out.sigma.ptr<float>(v);
      const Eigen::Vector3f row_ray(-cx / fx, (static_cast<float>(v) - cy) / fy, 1.0F);
      for (int u = 0; u < size.width; ++u) {
        const float z = z_row[u];
        if (!(z > 0)) continue;
        const Eigen::Vector3f x = z * (row_ray + Eigen::Vector3f(static_cast<float>(u) / fx, 0, 0));
        const float s = std::max(s_row[u], 1e-6F);
        int tested = 0, agreed = 0;
        float weight_sum = 1.0F / (s * s), weighted_z = z * weight_sum;
        for (std::size_t j = 0; j < transfers.size(); ++j) {
          const Eigen::Vector3f xj = transfers[j].r * x + transfers[j].t;
          if (!(xj.z() > 0)) continue;
          const float inverse_z = 1.0F / xj.z();
          const float pu = fx * xj.x() * inverse_z + cx + 0.5F;
          const float pv = fy * xj.y() * inverse_z + cy + 0.5F;
          if (!(pu >= 0 && pv >= 0 && pu < static_cast<float>(size.width) &&
                pv < static_cast<float>(size.height))) {
            continue;
          }
          const int qu = static_cast<int>(pu), qv = static_cast<int>(pv);
          const float zj = neighbours[j].depth.ptr<float>(qv)[qu];
          if (!(zj > 0)) continue;
          ++tested;
          const float sj = std::max(neighbours[j].sigma.ptr<float>(qv)[qu], 1e-6F);
          const float difference = zj - xj.z();
          if (difference * difference > tolerance * tolerance * (s * s + sj * sj)) continue;
          ++agreed;
          // The neighbour's point, zj / xj.z along its ray, back in the centre frame.
          const float scale = zj * inverse_z;
          const float depth_here = scale * z + (scale - 1.0F) * transfers[j].back_z_t;
          weighted_z += depth_here / (sj * sj);
          weight_sum += 1.0F / (sj * sj);
        }
        if (tested == 0) continue;
        ++tested_here;
        if (agreed < std::min(min_agree, tested)) {
          z_out[u] = 0;
          s_out[u] = 0;
          ++dropped_here;
        } else if (options.average) {
          z_out[u] = weighted_z / weight_sum;
          s_out[u] = 1.0F / std::sqrt(weight_sum);
        }
      }
    }
    tested_total += tested_here;
    dropped_total += dropped_here;
  });
  out.tested = tested_total;
  out.dropped = dropped_total;
  return out;
}

}  // namespace semap
