#pragma once

#include "fusion/rolling_tsdf.h"
#include "groundmap/groundmap_sequence.h"
#include "octree/octree_sequence.h"
#include "odometry/visual_odometry.h"
#include "pipeline/pipeline.h"
#include "recursive/recursive_labeller.h"
#include "segmentation/label_sequence.h"
#include "semantic3d/semantic3d_sequence.h"
#include "stereo/disparity.h"

namespace semap {

/// Options of every stage of `semap run`, each with documented defaults.
struct PipelineConfig {
  StereoOptions stereo;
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
  /// The overhead ground map and its frame labels (ResolveGroundMapLabels: "auto", "gt",
  /// "project" or a labels folder).
  GroundMapSequenceOptions groundmap;
  std::string groundmap_labels = "auto";
  /// The recursive labeller's model (`semap train-recursive`); empty = no recursive stage. Its
  /// depth source and poses follow gt_depth and given_poses.
  std::string recursive_model;
  RecursiveOptions recursive;
};

/// The stages of `semap run`, in dependency order.
Pipeline MakeDefaultPipeline(const PipelineConfig& config);

}  // namespace semap
