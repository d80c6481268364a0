#include "odometry/odometry_sequence.h"

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/logging.h"
#include "eval/odometry_metrics.h"

namespace semap {

nlohmann::json OdometrySequenceSummary::ToJson() const {
  nlohmann::json j = {{"frames", frames},
                      {"lost", lost},
                      {"failures", failures},
                      {"ms_per_frame", ms_per_frame},
                      {"mean_inliers", mean_inliers}};
  if (!accuracy.is_null()) j["accuracy"] = accuracy;
  return j;
}

OdometrySequenceSummary RunOdometry(const Dataset& dataset, const OdometrySequenceOptions& options,
                                    Progress& progress) {
  if (dataset.is_area()) {
    throw Error(dataset.root(), "is an area of " + std::to_string(dataset.drives().size()) +
                                    " drives: run the odometry on each drive");
  }
  const int end = options.end_frame < 0 ? dataset.size() : options.end_frame;
  if (options.first_frame < 0 || end > dataset.size() || options.first_frame + 2 > end) {
    throw Error(
        "frame range " + std::to_string(options.first_frame) + ":" + std::to_string(end) +
        " must hold at least two frames of the dataset's 0:" + std::to_string(dataset.size()));
  }
  if (dataset.num_right_images() == 0) {
    throw Error(dataset.root(), "has no right images: stereo odometry needs stereo pairs");
  }
  const StereoRig& rig = dataset.rig();
  Pose world_from_first_ref = Pose::Identity();
  if (options.anchor_to_dataset && dataset.has_poses()) {
    world_from_first_ref = dataset.poses()[options.first_frame];
  }
  StereoOdometry odometry(rig, options.odometry, world_from_first_ref * rig.reference_from_left);
  OdometrySequenceSummary summary;
  double ms = 0, inliers = 0;
  int tracked = 0;
  progress.BeginStage("odometry", end - options.first_frame);
  for (int i = options.first_frame; i < end; ++i) {
    cv::Mat left, right;
    try {
      Frame frame = dataset.LoadFrame(i);
      left = frame.left;
      right = frame.right;
      if (left.channels() == 3) cv::cvtColor(left, left, cv::COLOR_BGR2GRAY);
      if (right.channels() == 3) cv::cvtColor(right, right, cv::COLOR_BGR2GRAY);
    } catch (const Error& e) {
      LogWarning(std::string("odometry: ") + e.what());
    }
    const OdometryFrameResult r = odometry.Track(left, right);
    ms += r.ms;
    if (r.status == TrackingStatus::kLost) {
      ++summary.lost;
      summary.failures.push_back({{"frame", i}, {"problem", r.problem}});
      LogWarning("odometry: frame " + std::to_string(i) + " lost: " + r.problem);
    } else if (r.status == TrackingStatus::kTracked) {
      inliers += r.inliers;
      ++tracked;
    }
    progress.Advance();
  }
  progress.EndStage();
  summary.frames = end - options.first_frame;
  summary.ms_per_frame = ms / summary.frames;
  summary.mean_inliers = tracked > 0 ? inliers / tracked : 0;
  const Pose left_from_ref = rig.reference_from_left.inverse();
  for (const Pose& world_from_left : odometry.trajectory()) {
    summary.world_from_cam.push_back(world_from_left * left_from_ref);
  }
  if (dataset.has_poses()) {
    const std::vector<Pose> truth(dataset.poses().begin() + options.first_frame,
                                  dataset.poses().begin() + end);
    summary.accuracy = EvaluateOdometry(truth, summary.world_from_cam).ToJson();
  }
  return summary;
}

}  // namespace semap
