#include "stereo/depth_sequence.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "core/error.h"
#include "io/pfm.h"
#include "io/project.h"
#include "small_street.h"
#include "testing.h"

namespace semap {
namespace {

namespace fs = std::filesystem;

class DepthSequenceTest : public testing::SmallStreetTest<12> {};

double MedianError(const DepthSequenceSummary& s) {
  return s.accuracy.at("median_rel_error_pct").get<double>();
}

TEST_F(DepthSequenceTest, TheMultiViewTestAveragesNoiseAndDropsOutliers) {
  const Dataset street = Street();
  DepthSequenceOptions plain;
  plain.stereo.num_disparities = 64;
  plain.skip = {5};
  const DepthSequenceSummary one =
      ComputeDepthSequence(street, plain, Dir() / "plain", NullProgress());
  DepthSequenceOptions multiview = plain;
  multiview.consistency.neighbours = 2;
  multiview.world_from_ref = PoseSource{"dataset"}.Resolve(nullptr, &street);
  const DepthSequenceSummary many =
      ComputeDepthSequence(street, multiview, Dir() / "multiview", NullProgress());
  std::printf("median %.2f -> %.2f %%, bad-2 %.2f -> %.2f %%, dropped %.2f %%\n", MedianError(one),
              MedianError(many), one.accuracy.at("bad_2px_pct").get<double>(),
              many.accuracy.at("bad_2px_pct").get<double>(), many.consistency_dropped_pct);
  EXPECT_EQ(one.frames, 11);
  EXPECT_EQ(many.frames, 11);
  EXPECT_EQ(many.outputs, one.outputs);  // the same depth and sigma maps, frame 5 left out
  EXPECT_FALSE(fs::exists(DepthMapPath(Dir() / "multiview", 5)));
  // Deterministic (a fixed street, SGBM's result does not depend on its threads). Measured:
  // median relative error 3.85 % -> 3.20 %, bad-2 px 6.09 % -> 5.33 %, 1.14 % of the tested
  // depths dropped.
  EXPECT_LT(MedianError(many), 0.9 * MedianError(one));
  EXPECT_LT(many.accuracy.at("bad_2px_pct").get<double>(),
            one.accuracy.at("bad_2px_pct").get<double>() - 0.5);
  EXPECT_GT(many.consistency_dropped_pct, 0.2);
  EXPECT_LT(many.consistency_dropped_pct, 3.0);
  EXPECT_EQ(one.consistency_dropped_pct, 0.0);
  // A kept depth's sigma shrinks when neighbours confirm it.
  const cv::Mat sigma_one = ReadPfm(DepthSigmaPath(Dir() / "plain", 6));
  const cv::Mat sigma_many = ReadPfm(DepthSigmaPath(Dir() / "multiview", 6));
  EXPECT_LT(cv::mean(sigma_many, sigma_many > 0)[0], 0.8 * cv::mean(sigma_one, sigma_one > 0)[0]);
}

TEST_F(DepthSequenceTest, TheMultiViewTestNeedsAPoseForEveryFrame) {
  const Dataset street = Street();
  DepthSequenceOptions options;
  options.consistency.neighbours = 2;
  options.world_from_ref.resize(5, Pose::Identity());
  EXPECT_NE(testing::ErrorOf([&] {
              ComputeDepthSequence(street, options, Dir() / "no_poses", NullProgress());
            }).find("needs a pose for every frame up to 12, got 5"),
            std::string::npos);
}

}  // namespace
}  // namespace semap
