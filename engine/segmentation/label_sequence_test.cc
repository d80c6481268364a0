#include "segmentation/label_sequence.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "io/frame_labels.h"
#include "segmentation/training_set.h"
#include "synth/sequence.h"
#include "testing.h"

namespace semap {
namespace {

namespace fs = std::filesystem;
using testing::ErrorOf;

// Two small synthetic streets (a quarter of the KITTI size): a model trained on one labels the
// other, as the demo does at full size.
SynthOptions Street(uint64_t seed, int frames) {
  SynthOptions o;
  o.seed = seed;
  o.frames = frames;
  o.ShrinkImages(4);
  return o;
}

class LabelSequenceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::ScratchDir;
    WriteSynthSequence(Street(3, 8), dir_->path() / "train", NullProgress());
    WriteSynthSequence(Street(4, 5), dir_->path() / "test", NullProgress());
    const Dataset train = Dataset::Open(dir_->path() / "train");
    const LabelSet labels = LabelSet::Load("road13");
    SegmentationOptions options;
    options.num_textons = 24;
    options.pixels_per_image = 1500;
    options.forest.num_trees = 4;
    options.forest.max_depth = 14;
    model_ = new SegmentationModel(SegmentationModel::Train(
        TrainingSetFromDataset(train, labels, {}), labels, options, NullProgress()));
  }
  static void TearDownTestSuite() {
    delete model_;
    delete dir_;
  }
  static testing::ScratchDir* dir_;
  static SegmentationModel* model_;
};

testing::ScratchDir* LabelSequenceTest::dir_ = nullptr;
SegmentationModel* LabelSequenceTest::model_ = nullptr;

TEST_F(LabelSequenceTest, LabelsEveryFrameAndTheCrfHelps) {
  const Dataset test = Dataset::Open(dir_->path() / "test");
  LabelSequenceOptions options;
  options.skip = {2};
  const fs::path out = dir_->path() / "labels";
  const LabelSequenceSummary s = LabelSequence(test, *model_, options, out, NullProgress());
  EXPECT_EQ(s.frames, 4);
  EXPECT_EQ(s.skipped, 1);
  for (int i = 0; i < 5; ++i) {
    for (const fs::path& file :
         {LabelIndexPath(out, FrameStem(i)), LabelColorPath(out, FrameStem(i)),
          ClassScoresPath(out, FrameStem(i))}) {
      EXPECT_EQ(fs::exists(file), i != 2) << file;
    }
  }
  // What the later stages read back is what was written, with the CRF's labels.
  const FrameLabels read = LoadFrameLabels(test, {.dir = out}, 0, LabelSet::Load("road13"));
  ASSERT_TRUE(read.scores.has_value());
  EXPECT_EQ(read.labels.size(), test.image_size());
  ASSERT_TRUE(fs::exists(out / "evaluation.json"));
  const double unary = s.scores["unary"]["global_pct"].get<double>();
  const double crf = s.scores["crf"]["global_pct"].get<double>();
  // Measured 85.0 % unary and 89.3 % after the default CRF (class-weighted Potts + Robust P^N)
  // on these quarter-size frames (a small forest trained on 8 frames of another street), the
  // same on every run. Half a point of room for float differences between CPUs; the CRF must
  // keep most of its 4.3-point gain.
  EXPECT_NEAR(unary, 85.0, 0.5);
  EXPECT_NEAR(crf, 89.3, 0.5);
  EXPECT_GE(crf, unary + 3.5);
  EXPECT_LT(s.energy_crf, s.energy_unary_argmin);
}

TEST_F(LabelSequenceTest, BadInputErrors) {
  const Dataset test = Dataset::Open(dir_->path() / "test");
  LabelSequenceOptions options;
  options.first_frame = 7;
  EXPECT_NE(ErrorOf([&] {
              LabelSequence(test, *model_, options, dir_->path() / "e1", NullProgress());
            }).find("no frames to label"),
            std::string::npos);
  options = {};
  options.stride = 0;
  EXPECT_NE(ErrorOf([&] {
              LabelSequence(test, *model_, options, dir_->path() / "e2", NullProgress());
            }).find("stride"),
            std::string::npos);
  options = {};
  options.crf = LabelSequenceOptions::Crf::kPn;
  options.image_crf.segmentations.clear();
  EXPECT_NE(ErrorOf([&] {
              LabelSequence(test, *model_, options, dir_->path() / "e3", NullProgress());
            }).find("segmentation"),
            std::string::npos);
  EXPECT_THROW(ParseCrfMode("dense"), Error);
  EXPECT_EQ(ParseCrfMode(CrfModeName(LabelSequenceOptions::Crf::kPn)),
            LabelSequenceOptions::Crf::kPn);
}

}  // namespace
}  // namespace semap
