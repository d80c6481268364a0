#include "eval/odometry_metrics.h"

#include <Eigen/SVD>
#include <cmath>

#include "core/error.h"

namespace semap {
namespace {

std::vector<double> CumulativeDistances(const std::vector<Pose>& poses) {
  std::vector<double> d(poses.size(), 0.0);
  for (size_t i = 1; i < poses.size(); ++i) {
    d[i] = d[i - 1] + (poses[i].translation() - poses[i - 1].translation()).norm();
  }
  return d;
}

int LastFrameFromSegmentLength(const std::vector<double>& dist, int first, double length) {
  for (size_t i = first; i < dist.size(); ++i) {
    if (dist[i] > dist[first] + length) return static_cast<int>(i);
  }
  return -1;
}

// Rigid alignment (no scale) of `source` points onto `target` (Umeyama 1991).
Pose AlignRigid(const std::vector<Vec3>& source, const std::vector<Vec3>& target) {
  Vec3 mean_s = Vec3::Zero(), mean_t = Vec3::Zero();
  for (size_t i = 0; i < source.size(); ++i) mean_s += source[i], mean_t += target[i];
  mean_s /= source.size();
  mean_t /= target.size();
  Mat3 cov = Mat3::Zero();
  for (size_t i = 0; i < source.size(); ++i) {
    cov += (target[i] - mean_t) * (source[i] - mean_s).transpose();
  }
  Eigen::JacobiSVD<Mat3> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 s = Mat3::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) s(2, 2) = -1;
  Pose t = Pose::Identity();
  t.linear() = svd.matrixU() * s * svd.matrixV().transpose();
  t.translation() = mean_t - t.linear() * mean_s;
  return t;
}

}  // namespace

nlohmann::json OdometryMetrics::ToJson() const {
  nlohmann::json per_length = nlohmann::json::array();
  for (size_t i = 0; i < lengths_m.size(); ++i) {
    per_length.push_back({{"length_m", lengths_m[i]},
                          {"translation_pct", length_translation_pct[i]},
                          {"rotation_deg_per_m", length_rotation_deg_per_m[i]}});
  }
  return {{"translation_error_pct", translation_error_pct},
          {"rotation_error_deg_per_m", rotation_error_deg_per_m},
          {"segments", segments},
          {"ate_rmse_m", ate_rmse_m},
          {"path_length_m", path_length_m},
          {"per_length", per_length}};
}

OdometryMetrics EvaluateOdometry(const std::vector<Pose>& ground_truth,
                                 const std::vector<Pose>& estimate, int step) {
  if (ground_truth.size() != estimate.size()) {
    throw Error("ground truth has " + std::to_string(ground_truth.size()) +
                " poses but the estimate has " + std::to_string(estimate.size()));
  }
  if (ground_truth.size() < 2) throw Error("need at least two poses to evaluate odometry");
  const std::vector<double> dist = CumulativeDistances(ground_truth);
  OdometryMetrics m;
  m.path_length_m = dist.back();
  std::vector<double> lengths = {100, 200, 300, 400, 500, 600, 700, 800};
  if (m.path_length_m <= lengths.front()) {
    for (int i = 0; i < 8; ++i) lengths[i] = m.path_length_m * (i + 1) / 8.0 * 0.999;
  }
  double t_sum = 0, r_sum = 0;
  for (double length : lengths) {
    double length_sum = 0, length_rotation = 0;
    int length_count = 0;
    for (int first = 0; first < static_cast<int>(ground_truth.size()); first += step) {
      const int last = LastFrameFromSegmentLength(dist, first, length);
      if (last < 0) continue;
      const Pose gt_delta = ground_truth[first].inverse() * ground_truth[last];
      const Pose est_delta = estimate[first].inverse() * estimate[last];
      const Pose error = est_delta.inverse() * gt_delta;
      const double t_err = error.translation().norm() / length;
      const double r_err = RotationAngle(error) / length;
      t_sum += t_err;
      r_sum += r_err;
      length_sum += t_err;
      length_rotation += r_err;
      ++length_count;
      ++m.segments;
    }
    if (length_count > 0) {
      m.lengths_m.push_back(length);
      m.length_translation_pct.push_back(100 * length_sum / length_count);
      m.length_rotation_deg_per_m.push_back(length_rotation / length_count * 180.0 / M_PI);
    }
  }
  if (m.segments > 0) {
    m.translation_error_pct = 100 * t_sum / m.segments;
    m.rotation_error_deg_per_m = r_sum / m.segments * 180.0 / M_PI;
  }
  std::vector<Vec3> est_centres, gt_centres;
  for (size_t i = 0; i < ground_truth.size(); ++i) {
    est_centres.push_back(estimate[i].translation());
    gt_centres.push_back(ground_truth[i].translation());
  }
  const Pose align = AlignRigid(est_centres, gt_centres);
  double sq = 0;
  for (size_t i = 0; i < est_centres.size(); ++i) {
    sq += (align * est_centres[i] - gt_centres[i]).squaredNorm();
  }
  m.ate_rmse_m = std::sqrt(sq / est_centres.size());
  return m;
}

}  // namespace semap
