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
      ms += r.ms;
    }
    run.metrics = EvaluateOdometry(truth, odometry.trajectory());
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
  // Measured over 100 frames (80 m) with 2x2 anti-aliased rendering: BA 0.23 % and 0.0034 deg/m,
  // frame-to-frame 0.22 % and 0.0061 deg/m (0.0047-0.0061 over code revisions). On this short
  // drive the translation error of both is a shared 0.15 % scale bias of the stereo matches;
  // the windowed adjustment shows in the rotational drift. Bounds leave ~50 % margin.
  EXPECT_EQ(with_ba.lost, 0);
  EXPECT_EQ(without.lost, 0);
  EXPECT_LT(with_ba.metrics.translation_error_pct, 0.35);
  EXPECT_LT(without.metrics.translation_error_pct, 0.4);
  EXPECT_LT(with_ba.metrics.rotation_error_deg_per_m, 0.005);
  EXPECT_LT(with_ba.metrics.rotation_error_deg_per_m, without.metrics.rotation_error_deg_per_m);
  EXPECT_LT(with_ba.metrics.ate_rmse_m, 0.08);
}

TEST_F(OdometrySynth, Deterministic) {
  auto trajectory = [] {
    StereoOdometry odometry(sequence_->options().Rig(), OdometryOptions{}, Pose::Identity());
    for (int i = 0; i < 30; ++i) odometry.Track(frames_[i].first, frames_[i].second);
    return odometry.trajectory();
  };
  const auto a = trajectory(), b = trajectory();
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ((a[i].matrix() - b[i].matrix()).cwiseAbs().maxCoeff(), 0.0) << "frame " << i;
  }
}

TEST_F(OdometrySynth, CorruptedFrameInTheMiddleDoesNotStopTheRun) {
  const TrackRun run = Track(OdometryOptions{}, kFrames / 2);
  // The black frame is the only one lost (its pose is the constant-velocity prediction) and the
  // drive's error stays that of a clean run (measured 0.23 %).
  EXPECT_EQ(run.lost, 1);
  EXPECT_LT(run.metrics.translation_error_pct, 0.35);
}

TEST_F(OdometrySynth, JumpInTheSequenceIsReportedAndTrackingResumes) {
  // Frames 40..59 are missing: a 16 m jump the motion model cannot explain.
  StereoOdometry odometry(sequence_->options().Rig(), OdometryOptions{},
                          sequence_->WorldFromLeft(0));
  int lost = 0, tracked_after = 0;
  for (int i = 0; i < kFrames; ++i) {
    if (i >= 40 && i < 60) continue;
    const auto r = odometry.Track(frames_[i].first, frames_[i].second);
    lost += r.status == TrackingStatus::kLost;
    if (i > 61) tracked_after += r.status == TrackingStatus::kTracked;
  }
  EXPECT_GE(lost, 1);
  EXPECT_EQ(tracked_after, kFrames - 62);
}

}  // namespace
}  // namespace semap
