#pragma once
// Small models trained on a test's own street (a forest of 3 trees of depth 10, a k-NN model
// without pairwise tuning): for tests of the wiring of the labels and recursive stages, not of
// generalisation.

#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/progress.h"
#include "io/dataset.h"
#include "recursive/recursive_sequence.h"
#include "segmentation/segmentation_model.h"
#include "segmentation/training_set.h"

namespace semap::testing {

struct StreetModels {
  std::filesystem::path segmentation;  ///< `semap train`'s model
  std::filesystem::path recursive;     ///< `semap train-recursive`'s model
};

/// Trains both on every `frame_step`-th frame of `street` and saves them in `dir`.
inline StreetModels TrainStreetModels(const Dataset& street, const std::filesystem::path& dir,
                                      int frame_step) {
  const LabelSet labels = LabelSet::Load(*street.gt_label_set());
  DatasetTrainingOptions training;
  training.frame_step = frame_step;
  SegmentationOptions forest;
  forest.forest.num_trees = 3;
  forest.forest.max_depth = 10;
  StreetModels models{dir / "street.semapseg", dir / "street.semaprec"};
  SegmentationModel::Train(TrainingSetFromDataset(street, labels, training), labels, forest,
                           NullProgress())
      .Save(models.segmentation);
  RecursiveTrainOptions recursive;
  recursive.tune_pairwise = false;
  nlohmann::json report;
  TrainRecursiveModel(street, {}, recursive, report, NullProgress()).Save(models.recursive);
  return models;
}

}  // namespace semap::testing
