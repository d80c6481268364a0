#pragma once
// The options of every stage of `semap run` as one value: it round-trips through JSON
// (io/json_fields.h), each stage records its own part of it in the project manifest, and
// FromProject() puts those parts back together, so a project can be re-run with the options it
// was made with (the viewer's stage runner does).

#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>

#include "fusion/rolling_tsdf.h"
#include "groundmap/groundmap_sequence.h"
#include "io/json_fields.h"
#include "io/project.h"
#include "octree/octree_sequence.h"
#include "odometry/visual_odometry.h"
#include "pipeline/stage.h"
#include "recursive/recursive_labeller.h"
#include "segmentation/label_sequence.h"
#include "semantic3d/gt_export.h"
#include "semantic3d/semantic3d_sequence.h"
#include "stereo/consistency.h"
#include "stereo/disparity.h"

namespace semap {

/// Options of every stage of `semap run`, each with documented defaults.
struct PipelineConfig {
  /// The depth stage drops depths of stereo confidence below 0.05 and keeps those its
  /// multi-view test over 4 frames on either side confirms (poses as for fusion: given_poses).
  /// Chosen on the development streets: docs/results.md, "Multi-view consistency". The single
  /// commands (`semap depth`, `semap eval-depth`) default to plain SGBM.
  StereoOptions stereo = {.refine = {.min_confidence = 0.05F}};
  DepthConsistencyOptions depth_consistency = {.neighbours = 4};
  OdometryOptions odometry;
  FusionOptions fusion;
  /// The octree stage (depth source and poses as for fusion: gt_depth, given_poses).
  OctreeSequenceOptions octree;
  /// Later stages use the dataset's own poses (ground truth, GPS/INS) instead of the odometry.
  bool given_poses = false;
  /// The fusion stage fuses the dataset's ground-truth depth instead of the depth stage's.
  bool gt_depth = false;
  /// The image classifier's model (`semap train`); empty = no labels stage, and the semantic
  /// stages take the dataset's ground-truth labels ("auto" below). A model with 3D cues reads
  /// the depth stage's maps, or the ground-truth depth with gt_depth.
  std::string label_model;
  LabelSequenceOptions labelling;
  /// The labelled mesh (semantic3d stage) and where its frame labels come from
  /// (ResolveLabelSource: "auto", "gt", "project" or a labels folder).
  Semantic3dOptions semantic3d;
  std::string mesh_labels = "auto";
  /// The export stage: per-frame labels rendered from the labelled mesh.
  GtExportOptions export_gt;
  /// The overhead ground map and its frame labels (ResolveLabelSource: "auto", "gt",
  /// "project" or a labels folder).
  GroundMapSequenceOptions groundmap;
  std::string groundmap_labels = "auto";
  /// The recursive labeller's model (`semap train-recursive`); empty = no recursive stage. Its
  /// depth source and poses follow gt_depth and given_poses.
  std::string recursive_model;
  RecursiveOptions recursive;

  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("stereo", self.stereo);
    v("depth_consistency", self.depth_consistency);
    v("odometry", self.odometry);
    v("fusion", self.fusion);
    v("octree", self.octree);
    v(ProjectLayout::kGivenPosesKey, self.given_poses);
    v("gt_depth", self.gt_depth);
    v("label_model", self.label_model);
    v("labelling", self.labelling);
    v("semantic3d", self.semantic3d);
    v("mesh_labels", self.mesh_labels);
    v("export", self.export_gt);
    v("groundmap", self.groundmap);
    v("groundmap_labels", self.groundmap_labels);
    v("recursive_model", self.recursive_model);
    v("recursive", self.recursive);
  }
  nlohmann::json ToJson() const { return json::Write(*this); }
  /// Over the defaults; throws semap::Error naming an unknown key or a mistyped value, with
  /// `context` (e.g. the file) in front.
  static PipelineConfig FromJson(const nlohmann::json& j, const std::string& context) {
    return json::Read<PipelineConfig>(j, context);
  }
  /// The part of ToJson() under `keys`: what one stage records in the manifest.
  nlohmann::json Slice(std::initializer_list<const char*> keys) const;

  /// The config a project's stages ran with: the union of the parts their records hold, over
  /// the defaults; an option added since a record was made reads as the value its Semap ran
  /// with (e.g. one test-time scale), not as today's default. Throws semap::Error naming the
  /// manifest when two stages recorded different values for one key (e.g. given_poses), or a part
  /// cannot be read.
  static PipelineConfig FromProject(const Project& project);
};

/// A stage of the default pipeline: its options() is its part of the config (Slice), so the
/// manifest holds exactly what FromProject needs.
class ConfiguredStage : public Stage {
 public:
  ConfiguredStage(const PipelineConfig& config, std::initializer_list<const char*> keys)
      : options_(config.Slice(keys)) {}
  nlohmann::json options() const final { return options_; }

 private:
  nlohmann::json options_;
};

}  // namespace semap
