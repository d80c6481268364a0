#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>
#include <vector>

#include "core/pose.h"
#include "fusion/rolling_tsdf.h"
#include "groundmap/groundmap_sequence.h"
#include "io/dataset.h"
#include "odometry/visual_odometry.h"
#include "recursive/recursive_labeller.h"
#include "segmentation/label_sequence.h"
#include "semantic3d/semantic3d_sequence.h"
#include "stereo/consistency.h"
#include "stereo/disparity.h"
#include "synth/sequence.h"

namespace semap::app {

// An option taking one of an enum's names (the options struct's json::Names table).
template <class E, std::size_t N>
CLI::Option* AddChoice(CLI::App& cmd, const std::string& flag, E& value,
                       const json::Names<E, N>& names, const std::string& help) {
  return cmd.add_option(flag, value, help + ": " + names.Choices())
      ->transform(CLI::CheckedTransformer(names.ToMap(), CLI::ignore_case))
      ->default_str(names.Name(value));
}

// Options shared by several subcommands, registered as command-line flags.
void AddStereoOptions(CLI::App& cmd, StereoOptions& options);
/// The multi-view test of the depth maps (stereo/consistency.h): --multiview etc.
void AddDepthConsistencyOptions(CLI::App& cmd, DepthConsistencyOptions& options);
void AddOdometryOptions(CLI::App& cmd, OdometryOptions& options);
void AddSynthOptions(CLI::App& cmd, SynthOptions& options);
void AddFusionOptions(CLI::App& cmd, FusionOptions& options);
/// The labelled mesh's options and label source (ResolveLabelSource); flags are named
/// "--<prefix>method" etc. ("" for label-mesh, "mesh-label-" for run; the source is "--labels"
/// or "--mesh-labels").
void AddSemantic3dOptions(CLI::App& cmd, Semantic3dOptions& options, std::string& labels,
                          const std::string& prefix);

/// The ground map's options and label source (ResolveLabelSource); flags are named
/// "--<prefix>cell" etc. ("" for groundmap, "groundmap-" for run; the source is "--labels" or
/// "--groundmap-labels").
void AddGroundmapOptions(CLI::App& cmd, GroundMapSequenceOptions& options, std::string& labels,
                         const std::string& prefix);
/// The image CRF's terms and solver; flags "--<prefix>theta-p" etc. ("" for crf, "label-" for
/// run).
void AddImageCrfOptions(CLI::App& cmd, ImageCrfOptions& options, const std::string& prefix);
/// argv as a shell command line (single-quoted where needed), argv[0] as "semap": recorded in
/// model files as the command that made them.
std::string JoinCommandLine(int argc, char** argv);
/// Each fitted CRF parameter of `model` (ModelCrf) that `cmd` was not given as
/// --<prefix>theta-p ... --<prefix>class-weighting goes into `crf` / `class_weighting`, when the
/// model has a fit for the CRF's terms (`pn`: with Robust P^N); says on stderr what it took.
void UseModelCrf(const CLI::App& cmd, const std::string& prefix, const SegmentationModel& model,
                 bool pn, ImageCrfOptions& crf, double& class_weighting);
/// The same for labelling with `model` (the CRF mode decides the terms); none when the labelling
/// runs no CRF.
void UseModelCrf(const CLI::App& cmd, const std::string& prefix, const SegmentationModel& model,
                 LabelSequenceOptions& options);
/// Labelling a dataset (classifier stride, CRF mode and terms, scores encoding); flags
/// "--<prefix>crf" etc. ("" for label, "label-" for run).
void AddLabellingOptions(CLI::App& cmd, LabelSequenceOptions& options, const std::string& prefix);
/// The recursive labeller's options; flags "--<prefix>region-size" etc. ("" for recursive and
/// train-recursive, "recursive-" for run).
void AddRecursiveOptions(CLI::App& cmd, RecursiveOptions& options, const std::string& prefix);
/// The inputs of a command that works on a project folder: PROJECT, --dataset (default: the
/// project's), --poses (default: the dataset's, else the project's odometry) and --frames.
struct ProjectArgs {
  std::string project, dataset, poses = "project", frames = "0:";
};
/// Help of a --poses option (io/project.h PoseSource).
inline constexpr char kPosesHelp[] =
    "camera poses: project (those the project's stages ran on: the dataset's with "
    "--given-poses, else the odometry stage's, else the dataset's) | dataset | odometry | a "
    "KITTI poses file";
/// Registers the ProjectArgs options; `project_help` describes PROJECT (what is written there).
void AddProjectArgs(CLI::App& cmd, ProjectArgs& args, const std::string& project_help);
/// The dataset a project command works on: `dataset_arg` when given, else the one the project's
/// manifest names (throws semap::Error naming the manifest when it names none).
Dataset OpenCommandDataset(const std::filesystem::path& project, const std::string& dataset_arg);
/// The camera poses of a command: PoseSource{poses_arg} on the project folder (when it is a
/// project) and the dataset; throws semap::Error when that source has none.
std::vector<Pose> CommandPoses(const std::string& poses_arg, const Dataset& dataset,
                               const std::filesystem::path& project);
/// PROJECT/depth when the project has run the depth stage; otherwise throws semap::Error naming
/// the project and the `alternatives` (the command's other depth sources).
std::filesystem::path ProjectDepthDir(const std::filesystem::path& project,
                                      const std::string& alternatives);
/// "A:B" (half-open), "A:" or "N" into [first, end); end = -1 means to the last frame.
std::pair<int, int> ParseFrameRange(const std::string& text);

}  // namespace semap::app
