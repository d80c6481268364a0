#include "odometry/visual_odometry.h"

#include <chrono>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "core/error.h"

namespace semap {
namespace {

constexpr int kCircularPatchRadius = 3;

int Hamming(const cv::Mat& a, int row_a, const cv::Mat& b, int row_b) {
  const auto* x = a.ptr<uint64_t>(row_a);
  const auto* y = b.ptr<uint64_t>(row_b);
  int d = 0;
  for (int i = 0; i < 4; ++i) d += __builtin_popcountll(x[i] ^ y[i]);
  return d;
}

// Features of a frame in square cells, to find candidates near a predicted position quickly.
class FeatureGrid {
 public:
  FeatureGrid(const std::vector<StereoFeature>& features, int width, int height, int cell)
      : cell_(cell),
        cols_(width / cell + 1),
        rows_(height / cell + 1),
        cells_(static_cast<size_t>(cols_) * rows_) {
    for (size_t i = 0; i < features.size(); ++i) {
      cells_[Cell(features[i].u, features[i].v)].push_back(static_cast<int>(i));
    }
  }
  template <typename F>
  void ForEachNear(double u, double v, double radius, F&& f) const {
    const int c0 = std::max(0, static_cast<int>((u - radius) / cell_));
    const int c1 = std::min(cols_ - 1, static_cast<int>((u + radius) / cell_));
    const int r0 = std::max(0, static_cast<int>((v - radius) / cell_));
    const int r1 = std::min(rows_ - 1, static_cast<int>((v + radius) / cell_));
    for (int r = r0; r <= r1; ++r) {
      for (int c = c0; c <= c1; ++c) {
        for (int i : cells_[r * cols_ + c]) f(i);
      }
    }
  }

 private:
  int Cell(double u, double v) const {
    const int c = std::clamp(static_cast<int>(u / cell_), 0, cols_ - 1);
    const int r = std::clamp(static_cast<int>(v / cell_), 0, rows_ - 1);
    return r * cols_ + c;
  }
  int cell_, cols_, rows_;
  std::vector<std::vector<int>> cells_;
};

Pose PoseFromRvecTvec(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat r;
  cv::Rodrigues(rvec, r);
  Mat3 rotation;
  cv::cv2eigen(r, rotation);
  Pose pose = Pose::Identity();
  pose.linear() = rotation;
  pose.translation() = Vec3(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  return pose;
}

}  // namespace

void OdometryOptions::Check() const {
  features.Check();
  if (window < 2) throw Error("odometry options: window must be at least 2 frames");
  if (min_inliers < 6) throw Error("odometry options: min_inliers must be at least 6");
  if (!(ransac_reprojection_px > 0) || ransac_iterations < 10) {
    throw Error("odometry options: need ransac_reprojection_px > 0 and ransac_iterations >= 10");
  }
  if (!(match_radius_px > 0) || !(reinit_match_radius_px >= match_radius_px)) {
    throw Error("odometry options: need 0 < match_radius_px <= reinit_match_radius_px");
  }
}

const char* ToString(TrackingStatus status) {
  switch (status) {
    case TrackingStatus::kInitialised:
      return "initialised";
    case TrackingStatus::kTracked:
      return "tracked";
    case TrackingStatus::kLost:
      return "lost";
  }
  return "";
}

StereoOdometry::StereoOdometry(const StereoRig& rig, OdometryOptions options,
                               const Pose& world_from_first)
    : rig_(rig), options_(options) {
  options_.Check();
  world_from_cam_.reserve(1024);
  first_pose_ = world_from_first;
}

Vec3 StereoOdometry::Triangulate(const StereoFeature& f, const Pose& world_from_cam) const {
  const double z = rig_.DepthFromDisparity(f.disparity());
  return world_from_cam * rig_.left.Unproject(f.u, f.v, z);
}

Pose StereoOdometry::PredictCamFromWorld() const {
  const size_t n = world_from_cam_.size();
  if (n == 0) return first_pose_.inverse();
  if (n == 1 || !prediction_reliable_) return world_from_cam_.back().inverse();
  // Constant velocity: the last motion repeated.
  const Pose motion = world_from_cam_[n - 2].inverse() * world_from_cam_[n - 1];
  return (world_from_cam_[n - 1] * motion).inverse();
}

void StereoOdometry::CreateLandmarks(FrameState& frame) {
  const Pose& world_from_cam = world_from_cam_[frame.index];
  for (size_t i = 0; i < frame.features.features.size(); ++i) {
    StereoFeature& f = frame.features.features[i];
    if (f.landmark >= 0 || !f.has_depth()) continue;
    f.landmark = next_landmark_++;
    landmarks_[f.landmark] = Landmark{Triangulate(f, world_from_cam), {{frame.index, int(i)}}};
  }
}

void StereoOdometry::Reset(FrameState& frame) {
  landmarks_.clear();
  window_.clear();
  prediction_reliable_ = false;
  for (StereoFeature& f : frame.features.features) f.landmark = -1;
}

OdometryFrameResult StereoOdometry::Track(const cv::Mat& left, const cv::Mat& right) {
  const auto start = std::chrono::steady_clock::now();
  OdometryFrameResult result;
  FrameState frame;
  frame.index = static_cast<int>(world_from_cam_.size());
  bool usable = !left.empty() && left.type() == CV_8UC1 && left.size() == right.size() &&
                right.type() == CV_8UC1 && left.cols == rig_.left.width &&
                left.rows == rig_.left.height;
  if (usable) frame.features = DetectStereoFeatures(left, right, options_.features);
  frame.right = right;
  result.features = static_cast<int>(frame.features.features.size());
  for (const StereoFeature& f : frame.features.features) result.stereo += f.has_depth();

  const Pose predicted_cam_from_world = PredictCamFromWorld();
  auto finish = [&](const Pose& cam_from_world, TrackingStatus status, std::string problem) {
    world_from_cam_.push_back(cam_from_world.inverse());
    result.world_from_cam = world_from_cam_.back();
    result.status = status;
    result.problem = std::move(problem);
    if (status != TrackingStatus::kTracked) Reset(frame);
    CreateLandmarks(frame);
    window_.push_back(std::move(frame));
    while (static_cast<int>(window_.size()) > options_.window) window_.pop_front();
    if (status == TrackingStatus::kTracked && options_.bundle_adjustment) AdjustWindow();
    result.world_from_cam = world_from_cam_.back();
    result.ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return result;
  };

  if (window_.empty()) {
    return finish(predicted_cam_from_world, TrackingStatus::kInitialised, "");
  }
  // A blank or corrupted frame has (almost) no stereo features: rather than re-initialising on
  // it, keep tracking against the last good frame and record the predicted pose only.
  usable = usable && result.stereo >= options_.min_inliers;
  if (!usable) {
    world_from_cam_.push_back(predicted_cam_from_world.inverse());
    prediction_reliable_ = false;
    result.world_from_cam = world_from_cam_.back();
    result.status = TrackingStatus::kLost;
    result.problem = "blank, corrupted or mis-sized images (" + std::to_string(result.stereo) +
                     " stereo features)";
    return result;
  }

  // Match the previous frame's landmarks into this frame around their predicted positions.
  const FrameState& previous = window_.back();
  const Pose& world_from_previous = world_from_cam_[previous.index];
  const FeatureGrid grid(frame.features.features, left.cols, left.rows, 32);
  const double radius =
      prediction_reliable_ ? options_.match_radius_px : options_.reinit_match_radius_px;
  std::vector<cv::Point3d> object_points;
  std::vector<cv::Point2d> image_points;
  std::vector<std::pair<int, int>> pairs;  // (landmark, current feature)
  std::vector<int> best_for_current(frame.features.features.size(), -1);
  std::vector<int> best_distance(frame.features.features.size(), 1 << 20);
  struct Candidate {
    int landmark, current, distance;
  };
  std::vector<Candidate> candidates;
  for (size_t p = 0; p < previous.features.features.size(); ++p) {
    const StereoFeature& pf = previous.features.features[p];
    if (pf.landmark < 0 || !pf.has_depth()) continue;
    const Vec3 point_in_world = options_.bundle_adjustment
                                    ? landmarks_.at(pf.landmark).position_in_world
                                    : Triangulate(pf, world_from_previous);
    const Vec3 predicted = predicted_cam_from_world * point_in_world;
    if (predicted.z() < 0.5) continue;
    const Vec2 pixel = rig_.left.Project(predicted);
    int best = -1, best_d = 1 << 20, second_d = 1 << 20;
    grid.ForEachNear(pixel.x(), pixel.y(), radius, [&](int c) {
      const StereoFeature& cf = frame.features.features[c];
      if (!cf.has_depth() || std::hypot(cf.u - pixel.x(), cf.v - pixel.y()) > radius) return;
      const int d = Hamming(previous.features.descriptors, static_cast<int>(p),
                            frame.features.descriptors, c);
      if (d < best_d) {
        second_d = best_d;
        best_d = d;
        best = c;
      } else if (d < second_d) {
        second_d = d;
      }
    });
    if (best < 0 || best_d > options_.max_hamming || best_d > options_.ratio * second_d) continue;
    // Close the circle left(k-1) -> left(k) -> right(k) -> right(k-1) -> left(k-1): the right
    // images must agree around the two stereo matches.
    const StereoFeature& cf = frame.features.features[best];
    if (PatchNcc(previous.right, pf.u_right, pf.v, right, cf.u_right, cf.v, kCircularPatchRadius) <
        options_.circular_ncc) {
      continue;
    }
    candidates.push_back({pf.landmark, best, best_d});
    if (best_d < best_distance[best]) {
      best_distance[best] = best_d;
      best_for_current[best] = static_cast<int>(candidates.size()) - 1;
    }
    object_points.emplace_back(point_in_world.x(), point_in_world.y(), point_in_world.z());
  }
  // One landmark per current feature: keep the closest descriptor.
  std::vector<cv::Point3d> unique_objects;
  for (size_t i = 0; i < candidates.size(); ++i) {
    if (best_for_current[candidates[i].current] != static_cast<int>(i)) continue;
    const StereoFeature& cf = frame.features.features[candidates[i].current];
    unique_objects.push_back(object_points[i]);
    image_points.emplace_back(cf.u, cf.v);
    pairs.emplace_back(candidates[i].landmark, candidates[i].current);
  }
  result.matches = static_cast<int>(pairs.size());
  if (result.matches < options_.min_inliers) {
    return finish(predicted_cam_from_world, TrackingStatus::kLost,
                  "only " + std::to_string(result.matches) + " matches to the previous frame");
  }

  cv::Mat k;
  cv::eigen2cv(rig_.left.K(), k);
  cv::Mat r_pred;
  cv::eigen2cv(Mat3(predicted_cam_from_world.linear()), r_pred);
  cv::Mat rvec, tvec = (cv::Mat_<double>(3, 1) << predicted_cam_from_world.translation().x(),
                        predicted_cam_from_world.translation().y(),
                        predicted_cam_from_world.translation().z());
  cv::Rodrigues(r_pred, rvec);
  std::vector<int> inliers;
  const bool solved = cv::solvePnPRansac(unique_objects, image_points, k, cv::noArray(), rvec, tvec,
                                         /*useExtrinsicGuess=*/false, options_.ransac_iterations,
                                         static_cast<float>(options_.ransac_reprojection_px), 0.999,
                                         inliers, cv::SOLVEPNP_EPNP);
  result.inliers = static_cast<int>(inliers.size());
  if (!solved || result.inliers < options_.min_inliers) {
    return finish(predicted_cam_from_world, TrackingStatus::kLost,
                  "only " + std::to_string(result.inliers) + " PnP inliers of " +
                      std::to_string(result.matches) + " matches");
  }
  Pose cam_from_world = PoseFromRvecTvec(rvec, tvec);

  // Refine the pose alone on the stereo observations of the inliers (both modes).
  BundleProblem refine;
  refine.cam_from_world = {cam_from_world};
  refine.fixed = {false};
  for (int i : inliers) {
    const StereoFeature& cf = frame.features.features[pairs[i].second];
    refine.points_in_world.emplace_back(unique_objects[i].x, unique_objects[i].y,
                                        unique_objects[i].z);
    refine.observations.push_back(
        {0, static_cast<int>(refine.points_in_world.size()) - 1, cf.u, cf.v, cf.u_right});
  }
  refine.points_fixed = true;
  SolveBundle(rig_, refine, options_.bundle);
  cam_from_world = refine.cam_from_world[0];

  const Pose motion = world_from_cam_.back().inverse() * cam_from_world.inverse();
  const double rotation_deg = RotationAngle(motion) * 180 / M_PI;
  if (motion.translation().norm() > options_.max_translation_m ||
      rotation_deg > options_.max_rotation_deg) {
    char text[128];
    std::snprintf(text, sizeof(text), "implausible motion of %.1f m and %.1f deg in one frame",
                  motion.translation().norm(), rotation_deg);
    return finish(predicted_cam_from_world, TrackingStatus::kLost, text);
  }
  for (int i : inliers) {
    const auto [landmark, current] = pairs[i];
    frame.features.features[current].landmark = landmark;
    landmarks_.at(landmark).observations.emplace_back(frame.index, current);
  }
  prediction_reliable_ = true;
  return finish(cam_from_world, TrackingStatus::kTracked, "");
}

void StereoOdometry::AdjustWindow() {
  if (window_.size() < 2) return;
  const int first = window_.front().index;
  std::unordered_map<int, int> frame_slot;
  BundleProblem problem;
  for (const FrameState& f : window_) {
    frame_slot[f.index] = static_cast<int>(problem.cam_from_world.size());
    problem.cam_from_world.push_back(world_from_cam_[f.index].inverse());
    problem.fixed.push_back(f.index == first);
  }
  std::vector<int> point_landmark;
  for (auto it = landmarks_.begin(); it != landmarks_.end();) {
    Landmark& l = it->second;
    std::erase_if(l.observations, [first](const auto& o) { return o.first < first; });
    if (l.observations.empty()) {
      it = landmarks_.erase(it);
      continue;
    }
    if (l.observations.size() >= 2) {
      const int point = static_cast<int>(problem.points_in_world.size());
      problem.points_in_world.push_back(l.position_in_world);
      point_landmark.push_back(it->first);
      for (const auto& [frame_index, feature] : l.observations) {
        const int slot = frame_slot.at(frame_index);  // window frames need not be consecutive
        const StereoFeature& sf = window_[slot].features.features[feature];
        problem.observations.push_back({slot, point, sf.u, sf.v, sf.u_right});
      }
    }
    ++it;
  }
  if (problem.points_in_world.size() < 10) return;
  SolveBundle(rig_, problem, options_.bundle);
  for (const FrameState& f : window_) {
    world_from_cam_[f.index] = problem.cam_from_world[frame_slot.at(f.index)].inverse();
  }
  for (size_t i = 0; i < point_landmark.size(); ++i) {
    landmarks_.at(point_landmark[i]).position_in_world = problem.points_in_world[i];
  }
}

}  // namespace semap
