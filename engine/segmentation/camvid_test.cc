// Real data: a small model trained on a few CamVid training images must label CamVid
// validation images well above chance (skipped when ../shared/data is absent).
#include <gtest/gtest.h>

#include <cstdio>

#include "eval/label_metrics.h"
#include "io/image_io.h"
#include "segmentation/segmentation_model.h"
#include "segmentation/training_set.h"
#include "testing.h"

namespace semap {
namespace {

TEST(CamVid, SmallModelLabelsValidationImages) {
  SEMAP_REQUIRE_SHARED_DATA("camvid/train");
  const std::filesystem::path camvid = testing::SharedDataDir() / "camvid";
  const LabelSet labels = LabelSet::Load("camvid11");
  const TrainingSet all = TrainingSetFromFolders(camvid / "train", camvid / "trainannot", labels);
  // Every 9th training image: 41 images spread over the four sequences.
  constexpr int kStep = 9;
  const TrainingSet subset{(all.size + kStep - 1) / kStep,
                           [&](int i) { return all.load(i * kStep); }};
  SegmentationOptions o;
  o.pixels_per_image = 1500;
  o.forest.num_trees = 4;
  const SegmentationModel model = SegmentationModel::Train(subset, labels, o, NullProgress());

  const TrainingSet val = TrainingSetFromFolders(camvid / "val", camvid / "valannot", labels);
  ConfusionMatrix confusion(labels);
  for (int i = 0; i < val.size; i += 10) {
    const TrainingImage t = val.load(i);
    confusion.Add(t.labels, ArgmaxLabels(Classify(model, t.image)), t.source);
  }
  const LabelMetricsSummary s = confusion.Summary();
  std::printf("%s\n", confusion.ToTable().c_str());
  // Measured 76.3 % global accuracy and 48.7 % class-average recall (the full model trained on
  // all 367 images reaches 82.5 % / 62.0 % on all of val). Training is deterministic for a seed
  // whatever the thread count; the margin absorbs floating-point differences between builds.
  EXPECT_GT(s.global_accuracy, 0.72);
  EXPECT_GT(s.class_average_recall, 0.44);
}

}  // namespace
}  // namespace semap
