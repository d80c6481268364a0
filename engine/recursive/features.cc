#include "recursive/features.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace semap {
namespace {

struct Accumulator {
  double pixels = 0;
  double colour[6] = {};     // L a b R G B sums
  double colour_sq[6] = {};  // their squares
  double row = 0;
  double points = 0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
};

// The unit normal (singular vector of the smallest singular value) and the planarity
// 3 s3 / (s1 + s2 + s3) of the centred points; nullopt-like `valid` false below 3 points.
struct Shape {
  bool valid = false;
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();
  float planarity = 0;
};

Shape ShapeOf(const Accumulator& a) {
  Shape s;
  if (a.points < 3) return s;
  const Eigen::Vector3d mean = a.sum / a.points;
  const Eigen::Matrix3d scatter = a.outer - a.points * mean * mean.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  // Eigenvalues of the scatter matrix are the squared singular values, in increasing order.
  const Eigen::Vector3d sv = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  const double total = sv.sum();
  if (!(total > 0)) return s;
  s.valid = true;
  s.normal = eig.eigenvectors().col(0).cast<float>();
  s.planarity = static_cast<float>(3.0 * sv[0] / total);
  return s;
}

}  // namespace

void NodeFeatureOptions::Check() const {
  if (stride < 1 || stride > 8) throw Error("feature stride must be in [1, 8]");
  if (!(max_depth_m > 0)) throw Error("feature max depth must be > 0");
  if (min_points < 1) throw Error("nodes need at least one 3D point (min_points >= 1)");
}

FrameNodes ComputeFrameNodes(const cv::Mat& bgr, const cv::Mat& depth, const PinholeCamera& camera,
                             const Superpixels& superpixels, const NodeFeatureOptions& options) {
  options.Check();
  if (bgr.type() != CV_8UC3) throw Error("features need a BGR 8-bit colour image");
  if (depth.type() != CV_32FC1 || depth.size() != bgr.size() ||
      superpixels.labels.size() != bgr.size()) {
    throw Error("depth map and superpixels must be CV_32FC1 / CV_32SC1 of the image's size");
  }
  cv::Mat lab;
  cv::cvtColor(bgr, lab, cv::COLOR_BGR2Lab);
  const int n = superpixels.count;
  std::vector<Accumulator> acc(n);
  // Image adjacency (4-neighbours at the sampling stride).
  std::vector<std::vector<int>> neighbours(n);
  auto link = [&](int a, int b) {
    if (a == b) return;
    auto& list = neighbours[a];
    if (std::find(list.begin(), list.end(), b) == list.end()) {
      list.push_back(b);
      neighbours[b].push_back(a);
    }
  };
  const int stride = options.stride;
  for (int v = 0; v < bgr.rows; v += stride) {
    const cv::Vec3b* c_row = bgr.ptr<cv::Vec3b>(v);
    const cv::Vec3b* l_row = lab.ptr<cv::Vec3b>(v);
    const float* d_row = depth.ptr<float>(v);
    const int* s_row = superpixels.labels.ptr<int>(v);
    const int* s_next = v + stride < bgr.rows ? superpixels.labels.ptr<int>(v + stride) : nullptr;
    for (int u = 0; u < bgr.cols; u += stride) {
      const int id = s_row[u];
      if (u + stride < bgr.cols) link(id, s_row[u + stride]);
      if (s_next != nullptr) link(id, s_next[u]);
      Accumulator& a = acc[id];
      // OpenCV's 8-bit Lab: L * 255 / 100, a + 128, b + 128.
      const double c[6] = {l_row[u][0] * (100.0 / 255.0), l_row[u][1] - 128.0, l_row[u][2] - 128.0,
                           double(c_row[u][2]),           double(c_row[u][1]), double(c_row[u][0])};
      for (int k = 0; k < 6; ++k) {
        a.colour[k] += c[k];
        a.colour_sq[k] += c[k] * c[k];
      }
      a.row += v;
      a.pixels += 1;
      const float z = d_row[u];
      if (!(z > 0) || !(z <= options.max_depth_m)) continue;
      const Eigen::Vector3d p = camera.Unproject(u, v, z);
      a.points += 1;
      a.sum += p;
      a.outer += p * p.transpose();
    }
  }

  FrameNodes nodes;
  nodes.node_of_superpixel.assign(n, -1);
  std::vector<Shape> shapes(n);
  std::vector<double> mean_depth(n, 0.0);
  for (int s = 0; s < n; ++s) {
    const Accumulator& a = acc[s];
    if (a.points < options.min_points) continue;
    shapes[s] = ShapeOf(a);
    mean_depth[s] = a.sum.z() / a.points;
    nodes.node_of_superpixel[s] = nodes.size();
    nodes.superpixel.push_back(s);
    FeatureVector f{};
    for (int k = 0; k < 6; ++k) {
      const double mean = a.colour[k] / a.pixels;
      const double var = std::max(0.0, a.colour_sq[k] / a.pixels - mean * mean);
      const int mean_at = k < 3 ? kFeatureLabMean + k : kFeatureRgbMean + k - 3;
      const int std_at = k < 3 ? kFeatureLabStd + k : kFeatureRgbStd + k - 3;
      f[mean_at] = static_cast<float>(mean);
      f[std_at] = static_cast<float>(std::sqrt(var));
    }
    f[kFeatureRow] = static_cast<float>(a.row / a.pixels / bgr.rows);
    const Eigen::Vector3d centroid = a.sum / a.points;
    f[kFeatureCentroid + 0] = static_cast<float>(centroid.z());
    f[kFeatureCentroid + 1] = static_cast<float>(-centroid.y());
    f[kFeatureCentroid + 2] = static_cast<float>(std::abs(centroid.x()));
    f[kFeaturePlanarity] = shapes[s].planarity;
    f[kFeatureVertical] = shapes[s].valid ? std::abs(shapes[s].normal.y()) : 0.0F;
    nodes.features.push_back(f);
    nodes.centroid.push_back(centroid.cast<float>());
    nodes.lab_mean.push_back(
        Eigen::Vector3f(f[kFeatureLabMean], f[kFeatureLabMean + 1], f[kFeatureLabMean + 2]));
  }
  // Neighbourhood terms need every node's depth and normal, hence the second loop.
  for (int i = 0; i < nodes.size(); ++i) {
    const int s = nodes.superpixel[i];
    double depth_sum = 0, dot_sum = 0;
    int with_depth = 0, with_normal = 0;
    for (int j : neighbours[s]) {
      if (nodes.node_of_superpixel[j] < 0) continue;
      depth_sum += mean_depth[j];
      ++with_depth;
      if (shapes[s].valid && shapes[j].valid) {
        dot_sum += std::abs(shapes[s].normal.dot(shapes[j].normal));
        ++with_normal;
      }
    }
    FeatureVector& f = nodes.features[i];
    if (with_depth > 0 && mean_depth[s] < depth_sum / with_depth) {
      double sum = 0, sum_sq = 0;
      for (int j : neighbours[s]) {
        if (nodes.node_of_superpixel[j] < 0) continue;
        const double d = std::abs(mean_depth[s] - mean_depth[j]);
        sum += d;
        sum_sq += d * d;
      }
      const double mean = sum / with_depth;
      f[kFeatureInFront] = static_cast<float>(mean);
      f[kFeatureInFront + 1] =
          static_cast<float>(std::sqrt(std::max(0.0, sum_sq / with_depth - mean * mean)));
    }
    if (with_normal > 0)
      f[kFeatureNeighbourPlanarity] = static_cast<float>(1.0 - dot_sum / with_normal);
  }
  return nodes;
}

}  // namespace semap
