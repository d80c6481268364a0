#include "semantic3d/propagation.h"

#include <cstdlib>
#include <map>

#include "core/error.h"
#include "semantic3d/mesh_labelling.h"
#include "semantic3d/semantic3d_sequence.h"

namespace semap {

nlohmann::json PropagationSummary::ToJson() const {
  nlohmann::json j = export_summary.ToJson();
  j.erase("per_frame");
  j["source_frame"] = source_frame;
  j["faces_lifted"] = faces_lifted;
  j["by_distance"] = by_distance;
  return j;
}

PropagationSummary PropagateFrameLabels(const Dataset& dataset,
                                        const std::vector<Pose>& world_from_ref,
                                        const TriangleMesh& mesh, int source_frame,
                                        const FrameLabelSource& source,
                                        const std::vector<int>& targets,
                                        const GtExportOptions& options, const LabelSet& labels,
                                        const std::filesystem::path& out_dir, Progress& progress) {
  options.Check();
  if (source_frame < 0 || source_frame >= dataset.size()) {
    throw Error(dataset.root(), "frame " + std::to_string(source_frame) + " is not in the dataset");
  }
  if (static_cast<int>(world_from_ref.size()) != dataset.size()) {
    throw Error(dataset.root(), std::to_string(world_from_ref.size()) + " poses for " +
                                    std::to_string(dataset.size()) + " frames");
  }
  if (source.Available({source_frame}).empty()) {
    throw Error(source.dir, "frame " + std::to_string(source_frame) + " has no labels here");
  }
  const uint8_t void_id = labels.has_void() ? labels.void_id() : 255;
  const MeshLabelAccumulator votes = AccumulateFrames(
      dataset, world_from_ref, mesh, source, {source_frame}, options.max_depth_m, labels, progress);
  TriangleMesh lifted = mesh;
  lifted.face_labels = LabelByVote(mesh, votes, void_id).face_labels;
  lifted.face_instances.clear();
  PropagationSummary summary;
  summary.source_frame = source_frame;
  for (const uint8_t l : lifted.face_labels) summary.faces_lifted += l != void_id;
  if (summary.faces_lifted == 0) {
    throw Error(dataset.root(),
                "frame " + std::to_string(source_frame) + "'s labels reach no face of the mesh");
  }
  summary.export_summary = ExportGroundTruth(dataset, world_from_ref, lifted, targets, options,
                                             labels, {}, out_dir, progress);
  struct Row {
    int frames = 0;
    double coverage = 0;
    double agreement = 0;  // weighted by the frame's labelled pixels
    int64_t labelled = 0;
  };
  std::map<int, Row> rows;
  for (const GtExportFrame& f : summary.export_summary.frames) {
    if (f.agreement < 0) continue;
    Row& r = rows[std::abs(f.frame - source_frame)];
    ++r.frames;
    r.coverage += f.coverage;
    r.agreement += f.agreement * static_cast<double>(f.labelled);
    r.labelled += f.labelled;
  }
  summary.by_distance = nlohmann::json::array();
  for (const auto& [distance, r] : rows) {
    summary.by_distance.push_back(
        {{"distance", distance},
         {"frames", r.frames},
         {"coverage", r.coverage / r.frames},
         {"agreement", r.labelled > 0 ? r.agreement / static_cast<double>(r.labelled) : 0.0}});
  }
  return summary;
}

}  // namespace semap
