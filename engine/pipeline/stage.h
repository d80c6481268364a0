#pragma once
// A pipeline stage: a pure function of the dataset, the outputs of the stages it names as
// inputs, and its options. The pipeline caches its record in the project manifest under a key
// built from those, so `semap run` re-runs only what changed.

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/progress.h"
#include "io/dataset.h"
#include "io/project.h"

namespace semap {

struct SegmentProject;

struct StageContext {
  const Dataset& dataset;
  Project& project;
  Progress& progress;
  /// In a merge (PipelineOptions::merge_from, pipeline/segments.h): the segments whose outputs a
  /// mergeable stage combines, each with a record of that stage made with the same options;
  /// null in a plain run.
  const std::vector<SegmentProject>* segments = nullptr;
};

/// A file's path, size and modification time: stands for its content in a stage's options
/// (e.g. a model file), so that replacing the file invalidates the stage's cache.
nlohmann::json FileFingerprint(const std::filesystem::path& path);
/// The same for a folder's files (recursively): their number, bytes and newest time, so that
/// writing, replacing or removing any of them changes it.
nlohmann::json FolderFingerprint(const std::filesystem::path& dir);

/// For a stage that needs frame labels under the label source `spec` ("auto": the labels
/// stage's, else the ground truth): when there are none, the record of a skipped run, with one
/// warning line on how to get labels. nullopt when the stage can run.
std::optional<StageRecord> SkipWithoutFrameLabels(const std::string& stage, const std::string& spec,
                                                  const StageContext& context);

class Stage {
 public:
  virtual ~Stage() = default;
  /// Folder and manifest name, e.g. "check", "depth".
  virtual std::string name() const = 0;
  /// One line for `semap run --help` and the log.
  virtual std::string description() const = 0;
  /// The options that change the outputs: part of the cache key, and recorded in the manifest.
  /// The default pipeline's stages record their part of PipelineConfig::ToJson() here, so that
  /// PipelineConfig::FromProject can rebuild the config from the manifest.
  virtual nlohmann::json options() const = 0;
  /// What else identifies the inputs the options name, e.g. a model file's FileFingerprint, or
  /// a file the stage reads from the project (`project`: null before the project exists); part
  /// of the cache key only.
  virtual nlohmann::json fingerprint(const Project* project) const {
    (void)project;
    return nullptr;
  }
  /// Names of the stages whose outputs this one reads.
  virtual std::vector<std::string> inputs() const { return {}; }
  /// Names of stages whose outputs this one reads when the pipeline has them (e.g. the labels
  /// stage, else the ground truth): part of the cache key only then.
  virtual std::vector<std::string> optional_inputs() const { return {}; }
  /// Writes outputs under context.project.StageDir(name()) and returns the summary (figures for
  /// the report) and the outputs. Throws semap::Error for bad input, semap::Cancelled on cancel.
  virtual StageRecord Run(StageContext& context) = 0;
  /// Whether Merge can build this stage's outputs from the segments' (a merge runs the other
  /// stages whole, on the merged outputs of their inputs).
  virtual bool mergeable() const { return false; }
  /// Writes the outputs of the whole drive from the same stage's outputs in context.segments
  /// (docs/scale.md: exact where the sums allow) and returns the record, as Run does.
  virtual StageRecord Merge(StageContext& context);
};

}  // namespace semap
