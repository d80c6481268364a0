#pragma once

#include <filesystem>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "pipeline/stage.h"

namespace semap {

struct PipelineOptions {
  std::vector<std::string> only;  ///< run just these stages (and reuse the rest); empty = all
  bool force = false;             ///< re-run even when the cached record is valid
  /// Segment projects of this dataset (`semap run --frames`) to merge: the mergeable stages
  /// combine their outputs instead of running (pipeline/segments.h).
  std::vector<std::filesystem::path> merge_from;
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

/// What a run would do with one stage (Pipeline::Plan).
struct StagePlan {
  enum class Action {
    kNotRun,  ///< not asked for (--only) and not needed by a stage that is
    kReuse,   ///< its recorded output is valid for this dataset and these options
    kRun,
  };
  std::string name;
  Action action = Action::kNotRun;
  std::string key;        ///< the cache key it runs or is valid under (empty: not run)
  bool replaces = false;  ///< kRun over outputs recorded with other inputs or options
};

class Pipeline {
 public:
  void Add(std::unique_ptr<Stage> stage);
  const std::vector<std::unique_ptr<Stage>>& stages() const { return stages_; }

  /// Runs the stages in order into the project folder `project_dir` (created when missing).
  /// With options.only, runs the named stages and the inputs they need that have no valid
  /// output, and nothing after them. A stage writes into its staging folder and replaces its
  /// previous outputs and manifest record only when it finishes (Project::BeginStage), so a
  /// cancelled or failed run keeps the last good outputs and resumes where it stopped. Throws
  /// semap::Error naming an unknown stage in options.only.
  PipelineSummary Run(const Dataset& dataset, const std::filesystem::path& project_dir,
                      const PipelineOptions& options, Progress& progress) const;
  /// What Run would do with each stage, in order, without running anything; `project` holds
  /// the records (null: a project not made yet).
  std::vector<StagePlan> Plan(const Dataset& dataset, const Project* project,
                              const PipelineOptions& options) const;
  /// The stages a run with `only` may run: the named ones (all when empty) and their inputs,
  /// transitively. Throws semap::Error naming an unknown stage.
  std::set<std::string> Selected(const std::vector<std::string>& only) const;

 private:
  std::vector<std::unique_ptr<Stage>> stages_;
};

/// What identifies a dataset's content for caching: its location, frame count, file names and
/// the sizes and times of its calibration and pose files.
std::string DatasetFingerprint(const Dataset& dataset);

/// A short description of the dataset for the project manifest.
nlohmann::json DescribeDataset(const Dataset& dataset);

}  // namespace semap
