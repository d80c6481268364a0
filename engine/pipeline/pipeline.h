#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "pipeline/stage.h"

namespace semap {

struct PipelineOptions {
  std::vector<std::string> only;  ///< run just these stages (and reuse the rest); empty = all
  bool force = false;             ///< re-run even when the cached record is valid
};

struct StageOutcome {
  std::string name;
  bool reused = false;  ///< the cached output was still valid
  double seconds = 0;   ///< time of the run that produced the output
  nlohmann::json summary;
};

struct PipelineSummary {
  std::vector<StageOutcome> stages;
  double seconds = 0;
  /// One line per stage: name, time, and its headline figures.
  std::string BriefReport() const;
};

class Pipeline {
 public:
  void Add(std::unique_ptr<Stage> stage);
  const std::vector<std::unique_ptr<Stage>>& stages() const { return stages_; }

  /// Runs the stages in order into the project folder `project_dir` (created when missing).
  /// Records every finished stage in the manifest as soon as it finishes, so a cancelled or
  /// failed run resumes where it stopped. Throws semap::Error naming an unknown stage in
  /// options.only.
  PipelineSummary Run(const Dataset& dataset, const std::filesystem::path& project_dir,
                      const PipelineOptions& options, Progress& progress) const;

 private:
  std::vector<std::unique_ptr<Stage>> stages_;
};

/// What identifies a dataset's content for caching: its location, frame count, file names and
/// the sizes and times of its calibration and pose files.
std::string DatasetFingerprint(const Dataset& dataset);

/// A short description of the dataset for the project manifest.
nlohmann::json DescribeDataset(const Dataset& dataset);

}  // namespace semap
