#include "pipeline/export_stage.h"

#include <cmath>

#include "core/error.h"
#include "edit/annotation_store.h"
#include "io/frame_labels.h"
#include "io/pfm.h"
#include "pipeline/odometry_stage.h"
#include "semantic3d/labelled_mesh_io.h"

namespace semap {
namespace fs = std::filesystem;

GtExportInputs ProjectExportInputs(const ProjectLayout& layout, const LabelSet& labels,
                                   cv::Size image_size, const GtExportOptions& options,
                                   const fs::path& depth_dir, bool overrides) {
  GtExportInputs inputs;
  if (options.depth_check_m > 0) {
    if (!fs::is_directory(depth_dir)) {
      throw Error(depth_dir,
                  "is not a folder of depth maps; the depth check needs the frames' depth (the "
                  "project's depth stage, or export-gt --depth DIR)");
    }
    inputs.depth = [depth_dir](int frame) {
      const fs::path file = depth_dir / (FrameStem(frame) + ".pfm");
      return fs::exists(file) ? ReadPfm(file) : cv::Mat();
    };
  }
  if (overrides && fs::is_directory(layout.AnnotationLabelsDir())) {
    const std::optional<std::string> hand_set = AnnotationLabelSet(layout);
    if (hand_set && *hand_set != labels.name()) {
      throw Error(layout.AnnotationStatus(), "hand labels of label set " + *hand_set +
                                                 ", the mesh's is " + labels.name() +
                                                 " (export-gt --no-overrides leaves them out)");
    }
    auto store = std::make_shared<AnnotationStore>(layout, labels);
    inputs.override_labels = [store, image_size](int frame) -> std::optional<GtOverride> {
      std::optional<FrameAnnotation> a = store->Read(FrameStem(frame), image_size);
      if (!a) return std::nullopt;
      return GtOverride{a->labels, a->instances};
    };
  }
  return inputs;
}

fs::path ProjectExportMesh(const ProjectLayout& layout) {
  return fs::exists(layout.AnnotationMesh()) ? layout.AnnotationMesh() : layout.LabelledMesh();
}

nlohmann::json ExportStage::fingerprint(const Project* project) const {
  if (project == nullptr) return nullptr;
  const ProjectLayout& layout = project->layout();
  // What the pipeline does not make: the hand-labelled mesh (the semantic3d stage's is an
  // input, in the key through that stage's key; its file does not exist yet when a run plans)
  // and the hand labels, by their place in the project (opened by another path, the same).
  nlohmann::json mesh = FileFingerprint(layout.AnnotationMesh());
  nlohmann::json hand = FolderFingerprint(layout.AnnotationLabelsDir());
  mesh["path"] = layout.Relative(layout.AnnotationMesh());
  hand["path"] = layout.Relative(layout.AnnotationLabelsDir());
  return {mesh, hand};
}

StageRecord ExportStage::Run(StageContext& context) {
  const ProjectLayout& layout = context.project.layout();
  const fs::path mesh_path = ProjectExportMesh(layout);
  StageRecord record;
  if (!fs::exists(mesh_path)) {  // the semantic3d stage was skipped: no frame labels
    record.summary = {{"skipped", "no labelled mesh"}};
    return record;
  }
  const LabelSet labels = ResolveLabelSet(context.dataset, label_set_);
  const LabelledMesh mesh = ReadLabelledMesh(mesh_path, labels);
  const GtExportInputs inputs =
      ProjectExportInputs(layout, labels, context.dataset.image_size(), options_, layout.DepthDir(),
                          /*overrides=*/true);
  std::vector<int> frames;  // a segment's own frames (the export of a segment is not merged)
  for (int i = 0; i < context.dataset.size(); ++i) {
    if (context.dataset.IsCore(i)) frames.push_back(i);
  }
  const std::vector<Pose> poses = StagePoses(context.project, context.dataset, given_poses_);
  const fs::path out = context.project.StageDir(name());
  const GtExportSummary s = ExportGroundTruth(context.dataset, poses, mesh.mesh, frames, options_,
                                              labels, inputs, out, context.progress);
  // The folders stand for their files: a frame's files are named by GtExportLayout.
  record.outputs.push_back(name() + "/" + GtExportLayout(".").Summary().filename().string());
  for (const char* folder : GtExportLayout::kFolders)
    record.outputs.push_back(name() + "/" + folder);
  record.summary = {{"mesh", layout.Relative(mesh_path)},
                    {"frames", s.frames.size()},
                    {"holes_covered", s.holes_covered},
                    {"seconds", std::round(s.seconds * 100) / 100}};
  if (s.evaluation.contains("label_agreement")) {
    const auto pct = [](double share) { return std::round(share * 1e4) / 100; };
    record.summary["agreement_pct"] = pct(s.evaluation["label_agreement"]);
    record.summary["coverage_pct"] = pct(s.evaluation["truth_coverage"]);
  }
  return record;
}

}  // namespace semap
