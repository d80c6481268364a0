// The labeller end to end on small synthetic sequences written to disk: training, single-frame
// against recursive inference with perfect odometry, and the fallback on odometry failures.
#include "recursive/recursive_sequence.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "core/error.h"
#include "io/dataset.h"
#include "recursive/recursive_labeller.h"
#include "synth/sequence.h"
#include "testing.h"

namespace semap {
namespace {

// 1/2.5 of the KITTI geometry keeps rendering and labelling fast; superpixels shrink alike.
SynthOptions SmallSynth(std::uint64_t seed, int frames) {
  SynthOptions o;
  o.frames = frames;
  o.seed = seed;
  o.moving_vehicles = true;
  o.ShrinkImages(2.5);
  return o;
}

RecursiveOptions SmallLabeller() {
  RecursiveOptions o;
  o.superpixels.region_size_px = 12;
  o.superpixels.downsample = 1;
  o.features.stride = 1;
  return o;
}

struct Fixture {
  testing::ScratchDir dir;
  Dataset train, test;
  RecursiveModel model;
  nlohmann::json report;
  Fixture()
      : train((WriteSynthSequence(SmallSynth(11, 12), dir / "train", NullProgress()),
               Dataset::Open(dir / "train"))),
        test((WriteSynthSequence(SmallSynth(23, 16), dir / "test", NullProgress()),
              Dataset::Open(dir / "test"))) {
    RecursiveTrainOptions t;
    t.labeller = SmallLabeller();
    model = TrainRecursiveModel(train, {}, t, report, NullProgress());
  }
};

const Fixture& Shared() {
  static const Fixture* fixture = new Fixture();
  return *fixture;
}

double Global(const nlohmann::json& scores) { return scores["global_pct"].get<double>(); }

TEST(RecursiveSequence, RecursionWithPerfectOdometryBeatsSingleFrame) {
  const Fixture& f = Shared();
  EXPECT_GT(f.model.samples.size(), 1000U);
  RecursiveRunOptions run;
  run.labeller = SmallLabeller();
  testing::ScratchDir out;
  const RecursiveRunSummary s = RunRecursiveLabelling(f.test, f.model, {}, f.test.poses(), {}, run,
                                                      out.path(), NullProgress());
  EXPECT_EQ(s.frames, 16);
  EXPECT_EQ(s.fallbacks, 0);
  const double single = Global(s.evaluation["single"]);
  const double recursive = Global(s.evaluation["recursive"]);
  std::printf("single %.1f %%, recursive %.1f %%, coverage %.1f %%\n", single, recursive,
              s.evaluation["coverage_pct"].get<double>());
  // Measured with seeds 11 / 23, the same on every run: single 88.3 %, recursive 89.1 %
  // (coverage 64.4 %). Half a point of room for float differences between CPUs (OpenCV picks
  // its SIMD paths at run time); the recursion must keep most of its gain.
  EXPECT_NEAR(single, 88.3, 0.5);
  EXPECT_NEAR(recursive, 89.1, 0.5);
  EXPECT_GE(recursive, single + 0.5);  // measured +0.8 points
  EXPECT_TRUE(std::filesystem::exists(out / "index" / "000015.png"));
  EXPECT_TRUE(std::filesystem::exists(out / "color" / "000015.png"));
  EXPECT_TRUE(std::filesystem::exists(out / "scores" / "000015.npz"));
}

TEST(RecursiveSequence, FallsBackToSingleFrameOnOdometryFailure) {
  const Fixture& f = Shared();
  RecursiveRunOptions run;
  run.labeller = SmallLabeller();
  run.end_frame = 8;
  run.write_marginals = false;
  testing::ScratchDir out;
  // A lost frame, then a pose jump of 50 m at frame 6.
  std::vector<Pose> poses = f.test.poses();
  for (std::size_t i = 6; i < poses.size(); ++i) poses[i].translation().x() += 50;
  const RecursiveRunSummary s =
      RunRecursiveLabelling(f.test, f.model, {}, poses, {3}, run, out.path(), NullProgress());
  // Frame 3 (lost), 4 (no previous pose) and 6 (jump) are labelled alone.
  EXPECT_EQ(s.fallbacks, 3);
  // Single-frame frames equal the single-frame reference exactly, so the two scores differ
  // only through the recursive frames.
  const RecursiveRunSummary none =
      RunRecursiveLabelling(f.test, f.model, {}, {}, {}, run, out.path(), NullProgress());
  EXPECT_EQ(none.fallbacks, 7);
  EXPECT_EQ(Global(none.evaluation["single"]), Global(none.evaluation["recursive"]));
}

// Mean over nodes of the largest marginal: how sure the labelling is.
double MeanConfidence(const FrameLabelling& l, int num_labels) {
  double sum = 0;
  const size_t nodes = l.marginals.size() / num_labels;
  for (size_t n = 0; n < nodes; ++n) {
    sum += *std::max_element(l.marginals.begin() + n * num_labels,
                             l.marginals.begin() + (n + 1) * num_labels);
  }
  return sum / nodes;
}

// The labeller's inference frame by frame: a frame with no previous one (or a lost pose) is
// exactly its single-frame inference; with a pose, the previous frame's marginals join the tree
// as evidence, and the same view seen again from the same place is labelled more surely.
TEST(RecursiveLabeller, EvidenceFromThePreviousFrameSharpensTheMarginals) {
  const Fixture& f = Shared();
  const int k = f.model.num_labels;
  RecursiveLabeller labeller(f.model, SmallLabeller());
  const PinholeCamera& camera = f.test.rig().left;
  const Frame frame = f.test.LoadFrame(5, {.right = false, .ground_truth = true});
  const Pose pose = f.test.poses()[5] * f.test.rig().reference_from_left;

  const FrameLabelling first = labeller.Label(frame.left, frame.gt_depth, camera, pose);
  EXPECT_FALSE(first.used_previous);
  EXPECT_EQ(first.evidence_nodes, 0);
  const FrameLabelling first_alone = labeller.SingleFrame(first);
  EXPECT_EQ(first_alone.labels, first.labels);
  EXPECT_EQ(first_alone.marginals, first.marginals);
  const size_t nodes = first.labels.size();
  ASSERT_GT(nodes, 50U);
  ASSERT_EQ(first.marginals.size(), nodes * k);
  for (size_t n = 0; n < nodes; ++n) {
    double sum = 0;
    for (int c = 0; c < k; ++c) sum += first.marginals[n * k + c];
    ASSERT_NEAR(sum, 1.0, 1e-4) << "node " << n;
  }

  const FrameLabelling again = labeller.Label(frame.left, frame.gt_depth, camera, pose);
  EXPECT_TRUE(again.used_previous);
  // Every node of the previous frame is re-seen at the same place. Measured: mean confidence
  // rises from 0.951 to 0.976 with seeds 11 / 23 (the bound keeps 60 % of the gain).
  EXPECT_GT(again.evidence_nodes, static_cast<int>(nodes) / 2);
  std::printf("mean confidence %.3f alone, %.3f with the same view as evidence\n",
              MeanConfidence(first, k), MeanConfidence(again, k));
  EXPECT_GT(MeanConfidence(again, k), MeanConfidence(first, k) + 0.015);
  EXPECT_EQ(labeller.SingleFrame(again).marginals, first.marginals);

  const FrameLabelling lost = labeller.Label(frame.left, frame.gt_depth, camera, std::nullopt);
  EXPECT_FALSE(lost.used_previous);
  EXPECT_EQ(lost.marginals, first.marginals);
  EXPECT_THROW(labeller.Label(frame.left, cv::Mat(3, 3, CV_32FC1), camera, pose), Error);
}

TEST(RecursiveSequence, RejectsAPoseCountOtherThanTheFrameCount) {
  const Fixture& f = Shared();
  RecursiveRunOptions run;
  testing::ScratchDir out;
  std::vector<Pose> too_few(3, Pose::Identity());
  EXPECT_THROW(
      RunRecursiveLabelling(f.test, f.model, {}, too_few, {}, run, out.path(), NullProgress()),
      Error);
}

}  // namespace
}  // namespace semap
