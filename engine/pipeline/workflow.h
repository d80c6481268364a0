#pragma once
// `semap workflow`: a ready Snakemake workflow over drives (docs/scale.md). The drives are cut
// into segments of about `segment_frames` frames; the workflow (resources/workflow/Snakefile)
// runs the odometry once per drive, each segment as its own job (`semap run --frames A:B
// --context C`) and one merge per drive (`semap run --merge`), then one merge per map area of
// several drives (`semap run AREA --merge`), locally or on a Slurm cluster.

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "io/dataset.h"

namespace semap {

struct WorkflowOptions {
  int segment_frames = 500;  ///< frames of a segment's own, about; >= 1
  /// Frames a segment reads on either side of its own (StageContext: the multi-view depth
  /// test's neighbours, the recursive labeller's history), >= 0.
  int context = 40;
  std::string semap;            ///< the semap executable the jobs run (absolute)
  std::string label_model;      ///< `semap run --label-model`; empty = none
  std::string recursive_model;  ///< `semap run --recursive-model`; empty = none
  std::string run_options;      ///< further options for every `semap run`, verbatim
  /// Map areas: a name and its drives (their config names or dataset paths, two or more). Their
  /// drives run on their datasets' poses (one world frame, e.g. GNSS) instead of their odometry,
  /// and their projects merge into areas/<name>/project (io/area.cc).
  std::vector<std::pair<std::string, std::vector<std::string>>> areas;
  /// Throws semap::Error explaining the first unusable option.
  void Check() const;
};

/// The segments of a drive of `frames` frames: [first, end) ranges of about segment_frames each
/// that cover it, the last one at least half a segment long (a shorter rest joins it).
std::vector<std::pair<int, int>> SplitIntoSegments(int frames, int segment_frames);

/// The stages of the workflow's jobs (`semap run --only`, which adds their inputs): a segment's,
/// and a merge's, where the labelled mesh and the export run on the merged labels and mesh. With
/// a label model the labels stage runs, with a recursive model the recursive stage.
struct WorkflowStages {
  std::vector<std::string> segment, merge;
};
WorkflowStages JobStages(bool label_model, bool recursive_model);

/// Costs measured on the 2-core reference machine with 1241x376 frames (docs/scale.md, "Cost
/// per job"), from which the rules' resources come: seconds per frame of each job kind (the
/// segments' per own frame, their context included) and memory per job.
struct JobCosts {
  double odometry_s_per_frame = 0.13;  ///< the check and odometry stages, wall time
  double segment_s_per_frame = 2.4;    ///< without the labels and recursive stages
  double labels_s_per_frame = 1.2;     ///< the labels stage (classifier + CRF), one thread
  double recursive_s_per_frame = 0.03;
  double merge_s_per_frame = 0.6;  ///< joining and adding, the labelled mesh and the export
  /// Peak resident memory: a base and a part that grows with the frames of the job (the octree,
  /// the fusion tiles in reach), MB; the rules ask for a third more.
  double odometry_mem_mb = 120;
  double segment_mem_mb = 1000, segment_mem_mb_per_frame = 8.7;
  double merge_mem_mb = 1300, merge_mem_mb_per_frame = 8.5;
};

/// Writes the workflow for `datasets` into `dir`: Snakefile and profiles/ (copied from
/// resources/workflow), config.yaml (drives, segments, areas, options, per-rule resources),
/// areas/<name>.json (each area's dataset) and README.md (how to run it). Returns the files
/// written, relative to `dir`. Throws semap::Error naming a dataset that cannot be opened, an area
/// whose drives do not fit together, or `dir` when it cannot be written.
std::vector<std::string> WriteWorkflow(const std::vector<std::filesystem::path>& datasets,
                                       const WorkflowOptions& options,
                                       const std::filesystem::path& dir,
                                       const JobCosts& costs = {});

}  // namespace semap
