// The semantic octree of the synthetic street from ground-truth depth and poses: occupancy
// against the world mesh, labels against the ground-truth label images, and the hierarchical
// CRF densifying labels given in only one frame in four.

#include <gtest/gtest.h>

#include <cstdio>

#include "core/label_set.h"
#include "octree/octree_eval.h"
#include "octree/octree_sequence.h"
#include "synth/sequence.h"

namespace semap {
namespace {

class OctreeSynth : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SynthOptions options;
    options.frames = kFrames;
    options.seed = 7;
    sequence_ = std::make_unique<SynthSequence>(options);
    for (int i = 0; i < kFrames; ++i) views_.push_back(sequence_->Render(i).left);
  }
  static void TearDownTestSuite() {
    sequence_.reset();
    views_.clear();
  }

  /// Inserts every frame's depth (stride 2, up to 20 m); labels from every `label_every`-th.
  static SemanticOctree Build(int label_every) {
    SemanticOctree octree(OctreeOptions{}, kClasses, "road13");
    for (int i = 0; i < kFrames; ++i) {
      std::vector<Eigen::Vector3f> points;
      std::vector<std::uint8_t> labels;
      std::vector<float> unused;
      const Pose pose = sequence_->WorldFromLeft(i);
      BackProjectLabelled(views_[i].depth, views_[i].labels, nullptr, sequence_->options().Camera(),
                          pose, 2, 20.0, points, labels, unused);
      if (i % label_every != 0) labels.assign(labels.size(), 255);
      octree.InsertLabelled(pose.translation(), points, labels);
    }
    octree.UpdateInner();
    return octree;
  }

  static double LabelAccuracyPct(const SemanticOctree& octree) {
    LabelAccuracy accuracy(kClasses);
    for (int i = 0; i < kFrames; i += 3) {
      accuracy.AddView(octree, views_[i].labels, views_[i].depth, sequence_->options().Camera(),
                       sequence_->WorldFromLeft(i));
    }
    return accuracy.accuracy_pct();
  }

  static constexpr int kFrames = 12;
  static constexpr int kClasses = 13;
  static std::unique_ptr<SynthSequence> sequence_;
  static std::vector<synth::RenderedView> views_;
};

std::unique_ptr<SynthSequence> OctreeSynth::sequence_;
std::vector<synth::RenderedView> OctreeSynth::views_;

TEST_F(OctreeSynth, OccupancyMatchesTheWorldAndLabelsTheImages) {
  const SemanticOctree octree = Build(1);
  const OccupancyAccuracy occupancy = EvaluateOccupancy(octree, sequence_->world().SceneMesh());
  const double labels = LabelAccuracyPct(octree);
  std::printf("%s\nlabel accuracy %.2f %%\n", occupancy.ToJson().dump().c_str(), labels);
  EXPECT_GT(occupancy.occupied, 10000);
  // Measured (seed 7, 12 frames, 8 cm): 100 % of the occupied leaves within a leaf of the
  // mesh; 98.0 % of the free leaves over half a leaf from it (rays grazing the road free some
  // leaves the surface passes through, OctoMap's known effect); labels 99.9 %.
  EXPECT_GT(occupancy.occupied_near_surface_pct, 99.0);
  EXPECT_GT(occupancy.free_off_surface_pct, 97.0);
  EXPECT_GT(labels, 99.0);
}

TEST_F(OctreeSynth, HierarchicalCrfDensifiesSparseLabels) {
  SemanticOctree octree = Build(4);
  const double before = LabelAccuracyPct(octree);
  const OctreeCrfSummary crf = RunOctreeCrf(octree, OctreeCrfOptions{});
  const double after = LabelAccuracyPct(octree);
  std::printf("%s\nlabel accuracy %.2f %% -> %.2f %%\n", crf.ToJson().dump().c_str(), before,
              after);
  // Measured: 71.2 % of the occupied leaves labelled -> 89.7 %, accuracy 99.9 % -> 99.2 %.
  EXPECT_LT(crf.expansion.final_energy, crf.expansion.initial_energy);
  EXPECT_GT(crf.labelled_after_pct, crf.labelled_before_pct + 10);
  EXPECT_GT(after, 98.0);
}

}  // namespace
}  // namespace semap
