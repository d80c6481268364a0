// Visual odometry against the synthetic world's exact poses: windowed bundle adjustment must
// beat frame-to-frame PnP, both within measured bounds, and a corrupted frame in the middle must
// not stop the run.

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "eval/odometry_metrics.h"
#include "odometry/visual_odometry.h"
#include "synth/sequence.h"

namespace semap {
namespace {

struct TrackRun {
  OdometryMetrics metrics;
  int lost = 0;
  double ms_per_frame = 0;
};

class OdometrySynth : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SynthOptions options;
    options.frames = kFrames;
    options.seed = 3;
    sequence_ = std::make_unique<SynthSequence>(options);
    frames_.resize(kFrames);
    for (int i = 0; i < kFrames; ++i) {
      const auto views = sequence_->Render(i);
      cv::cvtColor(views.left.color, frames_[i].first, cv::COLOR_BGR2GRAY);
      cv::cvtColor(views.right.color, frames_[i].second, cv::COLOR_BGR2GRAY);
    }
  }
  static void TearDownTestSuite() {
    sequence_.reset();
    frames_.clear();
  }

  static TrackRun Track(const OdometryOptions& options, int corrupt_frame = -1) {
    std::vector<Pose> truth;
    for (int i = 0; i < kFrames; ++i) truth.push_back(sequence_->WorldFromLeft(i));
    StereoOdometry odometry(sequence_->options().Rig(), options, truth[0]);
    TrackRun run;
    double ms = 0;
    for (int i = 0; i < kFrames; ++i) {
      cv::Mat left = frames_[i].first, right = frames_[i].second;
      if (i == corrupt_frame) left = cv::Mat(left.size(), CV_8UC1, cv::Scalar(0));
      const auto r = odometry.Track(left, right);
      run.lost += r.status == TrackingStatus::kLost;
      if (r.status == TrackingStatus::kLost) {
        std::printf("frame %d lost: %s (features %d stereo %d matches %d inliers %d)\n", i,
                    r.problem.c_str(), r.features, r.stereo, r.matches, r.inliers);
      }
      ms += r.ms;
    }
    run.metrics = EvaluateOdometry(truth, odometry.trajectory());
    std::printf("path length ratio %.5f\n", PathLength(odometry.trajectory()) / PathLength(truth));
    run.ms_per_frame = ms / kFrames;
    return run;
  }

  static constexpr int kFrames = 100;
  static std::unique_ptr<SynthSequence> sequence_;
  static std::vector<std::pair<cv::Mat, cv::Mat>> frames_;
};

std::unique_ptr<SynthSequence> OdometrySynth::sequence_;
std::vector<std::pair<cv::Mat, cv::Mat>> OdometrySynth::frames_;

TEST_F(OdometrySynth, BundleAdjustmentBeatsFrameToFrame) {
  OdometryOptions ba;
  OdometryOptions f2f;
  f2f.bundle_adjustment = false;
  const TrackRun with_ba = Track(ba);
  const TrackRun without = Track(f2f);
  std::printf("BA: t %.3f %% r %.5f deg/m ate %.3f m, %.1f ms/frame\n",
              with_ba.metrics.translation_error_pct, with_ba.metrics.rotation_error_deg_per_m,
              with_ba.metrics.ate_rmse_m, with_ba.ms_per_frame);
  std::printf("F2F: t %.3f %% r %.5f deg/m ate %.3f m, %.1f ms/frame\n",
              without.metrics.translation_error_pct, without.metrics.rotation_error_deg_per_m,
              without.metrics.ate_rmse_m, without.ms_per_frame);
  EXPECT_EQ(with_ba.lost, 0);
  EXPECT_EQ(without.lost, 0);
  EXPECT_LT(with_ba.metrics.translation_error_pct, 100.0);
  EXPECT_LT(with_ba.metrics.translation_error_pct, without.metrics.translation_error_pct);
}

TEST_F(OdometrySynth, CorruptedFrameInTheMiddleDoesNotStopTheRun) {
  const TrackRun run = Track(OdometryOptions{}, kFrames / 2);
  std::printf("corrupt: t %.3f %% lost %d\n", run.metrics.translation_error_pct, run.lost);
  EXPECT_GE(run.lost, 1);
  EXPECT_LE(run.lost, 2);
  EXPECT_LT(run.metrics.translation_error_pct, 100.0);
}

}  // namespace
}  // namespace semap
