#pragma once
// Stereo visual odometry (METHODS.md section 1): bucketed features matched left-right and to the
// previous frame with a circular consistency check, frame-to-frame motion by PnP + RANSAC, then
// bundle adjustment over a sliding window of the last frames and the points they observe, with
// the oldest pose of the window fixed. Tracking failures are detected and the tracker
// re-initialises at the predicted pose.

#include <deque>
#include <nlohmann/json.hpp>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/camera.h"
#include "io/json_fields.h"
#include "odometry/bundle_adjustment.h"
#include "odometry/features.h"

namespace semap {

struct OdometryOptions {
  FeatureOptions features;
  bool bundle_adjustment = true;  ///< false: frame-to-frame PnP only (the baseline)
  int window = 20;                ///< frames in the bundle-adjustment window (>= 2)
  BundleOptions bundle;
  double ransac_reprojection_px = 2.0;
  int ransac_iterations = 300;
  int min_inliers = 20;            ///< fewer: tracking failure
  double max_translation_m = 5.0;  ///< larger motion between frames: tracking failure
  double max_rotation_deg = 20.0;
  double match_radius_px = 40;          ///< search radius around the predicted position
  double reinit_match_radius_px = 150;  ///< radius while the motion prediction is unreliable
  int max_hamming = 64;                 ///< ORB descriptor distance bound
  double ratio = 0.9;                   ///< best / second-best distance bound
  double circular_ncc = 0.6;            ///< right-image patch agreement closing the circle
  void Check() const;
  nlohmann::json ToJson() const { return json::Write(*this); }
  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("features", self.features);
    v("bundle_adjustment", self.bundle_adjustment);
    v("window", self.window);
    v("bundle", self.bundle);
    v("ransac_reprojection_px", self.ransac_reprojection_px);
    v("ransac_iterations", self.ransac_iterations);
    v("min_inliers", self.min_inliers);
    v("max_translation_m", self.max_translation_m);
    v("max_rotation_deg", self.max_rotation_deg);
    v("match_radius_px", self.match_radius_px);
    v("reinit_match_radius_px", self.reinit_match_radius_px);
    v("max_hamming", self.max_hamming);
    v("ratio", self.ratio);
    v("circular_ncc", self.circular_ncc);
  }
};

enum class TrackingStatus { kInitialised, kTracked, kLost };
const char* ToString(TrackingStatus status);

struct OdometryFrameResult {
  Pose world_from_cam = Pose::Identity();  ///< left camera, as estimated at this frame
  TrackingStatus status = TrackingStatus::kTracked;
  std::string problem;  ///< why tracking failed (kLost)
  int features = 0, stereo = 0, matches = 0, inliers = 0;
  double ms = 0;  ///< time of Track() for this frame
};

class StereoOdometry {
 public:
  /// `world_from_first` anchors the first frame (e.g. the dataset's first ground-truth pose).
  StereoOdometry(const StereoRig& rig, OdometryOptions options,
                 const Pose& world_from_first = Pose::Identity());

  /// Processes the next rectified grayscale pair (CV_8UC1). Never throws on bad images: a
  /// blank or corrupted frame is a tracking failure.
  OdometryFrameResult Track(const cv::Mat& left, const cv::Mat& right);

  /// world_from_cam of the left camera for every frame so far; poses inside the window keep
  /// improving until they leave it.
  const std::vector<Pose>& trajectory() const { return world_from_cam_; }

 private:
  struct FrameState {
    int index = 0;
    StereoFeatures features;
    cv::Mat right;  ///< kept for the circular check of the next frame
  };
  struct Landmark {
    Vec3 position_in_world;
    std::vector<std::pair<int, int>> observations;  ///< (frame index, feature index)
  };

  Pose PredictCamFromWorld() const;
  void CreateLandmarks(FrameState& frame);
  void Reset(FrameState& frame);
  void AdjustWindow();
  Vec3 Triangulate(const StereoFeature& f, const Pose& world_from_cam) const;

  StereoRig rig_;
  OdometryOptions options_;
  std::vector<Pose> world_from_cam_;
  std::deque<FrameState> window_;
  std::unordered_map<int, Landmark> landmarks_;
  int next_landmark_ = 0;
  Pose first_pose_ = Pose::Identity();  ///< world_from_cam of frame 0
  bool prediction_reliable_ = false;
};

}  // namespace semap
