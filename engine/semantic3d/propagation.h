#pragma once
// Label one frame, get its neighbours: the frame's 2D labels are lifted onto the 3D model (each
// face the frame sees takes the majority label of the pixels that see it, the face vote of
// mesh_labelling.h restricted to that frame) and the lifted faces are rendered into other frames
// as gt_export.h does (void where no lifted face is seen). The pre-labels carry as far as the
// frames see what the labelled frame saw.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/label_set.h"
#include "core/mesh.h"
#include "core/pose.h"
#include "core/progress.h"
#include "io/dataset.h"
#include "io/frame_labels.h"
#include "semantic3d/gt_export.h"

namespace semap {

struct PropagationSummary {
  int source_frame = 0;
  int64_t faces_lifted = 0;        ///< faces that took a label from the source frame
  GtExportSummary export_summary;  ///< the target frames, scored when the dataset has truth
  /// Per distance from the source frame (|target - source|): frames, mean labelled share of the
  /// truth's labelled pixels, pooled agreement where both label.
  nlohmann::json by_distance;
  nlohmann::json ToJson() const;
};

/// Lifts frame `source_frame`'s labels from `source` (e.g. the project's hand labels or the
/// ground truth) onto `mesh` and exports the lifted mesh into `targets` under `out_dir` (the
/// layout of gt_export.h; the frames' own hand labels are not applied). Throws semap::Error when
/// the frame has no labels in `source`, as ExportGroundTruth does, or when no face was lifted.
PropagationSummary PropagateFrameLabels(const Dataset& dataset,
                                        const std::vector<Pose>& world_from_ref,
                                        const TriangleMesh& mesh, int source_frame,
                                        const FrameLabelSource& source,
                                        const std::vector<int>& targets,
                                        const GtExportOptions& options, const LabelSet& labels,
                                        const std::filesystem::path& out_dir, Progress& progress);

}  // namespace semap
