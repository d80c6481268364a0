#pragma once
// Segments of a drive and their merge (docs/scale.md). `semap run --frames A:B --context C`
// runs the pipeline on a segment: frames [A - C, B + C) of the drive, of which [A, B) are its own
// ("core"). The per-frame stages that need neighbours (the multi-view depth test, the recursive
// labeller's history) run over all of them; the stages that accumulate a model (labels, fusion,
// octree, ground map, labelled mesh, export) over the core only, so that segments with disjoint
// cores add up to the whole drive. `semap run --merge SEGMENT...` then builds the drive's project
// from its segments' outputs, stage by stage (Stage::Merge).

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "io/dataset.h"
#include "io/project.h"

namespace semap {

struct StageContext;

/// Where a project's frames sit in the drive: its frame 0 is drive frame `offset`, and its own
/// frames are drive frames [core_first, core_end). A whole-dataset project is one segment with
/// offset 0 and every frame its own.
struct SegmentInfo {
  int offset = 0;
  int frames = 0;  ///< frames of the project's dataset, context included
  int core_first = 0, core_end = 0;

  int Global(int local) const { return offset + local; }
  /// A frame stem of the segment ("000003") in the drive's numbering; other stems unchanged.
  std::string GlobalStem(const std::string& stem) const;
  bool IsCore(int local) const { return Global(local) >= core_first && Global(local) < core_end; }
};

/// The manifest's description of a segment dataset (DescribeDataset's "segment").
nlohmann::json DescribeSegment(const Dataset& dataset);

/// A segment project to merge from.
struct SegmentProject {
  Project project;
  SegmentInfo segment;
};

/// Opens the segment projects of a merge into `dataset` (the whole drive) and checks them: each is
/// a project of this dataset's frames, their own frames are disjoint and together are all of the
/// dataset's frames. Sorted by their first frame. Throws semap::Error naming the manifest that
/// does not fit.
std::vector<SegmentProject> OpenSegments(const std::vector<std::filesystem::path>& dirs,
                                         const Dataset& dataset);

/// The frames a stage that accumulates a model leaves out: the check stage's bad frames and, in
/// a segment, the context frames.
std::vector<int> FramesLeftOut(const StageContext& context);

/// A per-frame file name: "<6 digits><rest>" (000012.pfm, 000012.sigma.pfm) gives 12.
std::optional<int> FrameOfFileName(const std::string& name);

/// Copies the per-frame files of each segment's `subdir` (its stage folder, recursively, e.g.
/// depth/ or labels/index/) whose frame is one of the segment's own into `to_dir`, renamed to
/// the drive's frame numbers. Files that are not per-frame are not copied. Returns the copied
/// paths relative to `to_dir`.
std::vector<std::string> CopyCoreFrameFiles(const std::vector<SegmentProject>& segments,
                                            const std::string& stage,
                                            const std::filesystem::path& to_dir);

/// Each segment's `part` (e.g. its fusion tiles), for a stage whose outputs add up.
std::vector<std::filesystem::path> SegmentParts(
    const std::vector<SegmentProject>& segments,
    const std::function<std::filesystem::path(const ProjectLayout&)>& part);

/// Marks a merged stage's record: "merged_segments", and its per-frame time `time_key` as the
/// segments' frame-weighted mean (the merge itself did not spend it).
void NoteMerge(StageRecord& record, const std::vector<SegmentProject>& segments,
               const std::string& stage, const std::string& time_key);

/// The frame-weighted mean of the number at `pointer` (a JSON pointer, "/ms_per_frame/total")
/// in the segments' records of `stage` (their summaries' "frames" as weights); 0 when a segment
/// lacks it. Times and rates, not accuracies: the segments' figures include their context.
double FrameWeightedMean(const std::vector<SegmentProject>& segments, const std::string& stage,
                         const std::string& pointer);

}  // namespace semap
