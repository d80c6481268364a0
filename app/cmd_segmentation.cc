// `semap train` and `semap label`: the unary pixel classifier (engine/segmentation).
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "cli_options.h"
#include "commands.h"
#include "core/error.h"
#include "edit/annotation_store.h"
#include "io/dataset.h"
#include "io/frame_labels.h"
#include "io/json_fields.h"
#include "io/project.h"
#include "segmentation/image_folder.h"
#include "segmentation/label_sequence.h"
#include "segmentation/segmentation_model.h"
#include "segmentation/training_set.h"
#include "terminal_progress.h"

namespace semap::app {
namespace fs = std::filesystem;

namespace {

// An option with its default shown, in the help's `group`.
template <class T>
void Add(CLI::App& cmd, const std::string& group, const std::string& flag, T& value,
         const std::string& help) {
  cmd.add_option(flag, value, help)->capture_default_str()->group(group);
}

void AddSegmentationOptions(CLI::App& cmd, SegmentationOptions& o) {
  AddChoice(cmd, "--kind", o.kind, kUnaryKindNames,
            "the classifier, textons + randomised forest or a small fully convolutional "
            "network (libtorch, CPU)");
  cmd.add_flag("!--no-mirror", o.mirror,
               "train on the images only, not also on their mirrors (the network: no random "
               "flips)");
  cmd.add_option("--class-balance", o.class_balance,
                 "class weights frequency^-B (the network: (median frequency / frequency)^B): "
                 "0 favours global accuracy, 1 class-average recall")
      ->capture_default_str();
  cmd.add_option("--seed", o.seed, "random seed (same data and seed: same model)")
      ->capture_default_str();

  const std::string forest = "forest (--kind forest)";
  Add(cmd, forest, "--textons", o.num_textons, "k-means textons (2..256)");
  Add(cmd, forest, "--cell", o.features.cell_px, "context grid cell side, pixels");
  Add(cmd, forest, "--orientation-bins", o.features.orientation_bins,
      "gradient-orientation context channels (HOG cells), 0 = none");
  cmd.add_flag("--normalise", o.features.normalise,
               "normalise every image's exposure and white balance before the features (for "
               "drives under different light, e.g. CamVid's dusk drive)")
      ->group(forest);
  Add(cmd, forest, "--pixels-per-image", o.pixels_per_image, "training pixels drawn per image");
  Add(cmd, forest, "--trees", o.forest.num_trees, "forest trees");
  Add(cmd, forest, "--max-depth", o.forest.max_depth, "tree depth limit");
  Add(cmd, forest, "--tests-per-node", o.forest.tests_per_node, "candidate split tests per node");
  Add(cmd, forest, "--max-offset", o.forest.max_offset_cells,
      "context rectangles at most this many cells from the pixel");

  const std::string network = "network (--kind fcn)";
  NetworkOptions& n = o.network;
  Add(cmd, network, "--width", n.width, "channels of the first stage (then 2x, 4x), 4..128");
  Add(cmd, network, "--scale", n.scale, "images are resized by this before the network, (0, 1]");
  Add(cmd, network, "--steps", n.steps, "optimiser steps (cosine learning-rate schedule)");
  Add(cmd, network, "--max-minutes", n.max_minutes, "stop training after this long");
  Add(cmd, network, "--batch", n.batch, "images per step");
  Add(cmd, network, "--crop-width", n.crop_width, "training crop width, network pixels");
  Add(cmd, network, "--crop-height", n.crop_height, "training crop height, network pixels");
  Add(cmd, network, "--learning-rate", n.learning_rate, "AdamW's initial learning rate");
  Add(cmd, network, "--weight-decay", n.weight_decay, "AdamW's weight decay");
  Add(cmd, network, "--photometric", n.photometric,
      "photometric jitter of the training crops (gamma, saturation, noise), 0 = none, up to 0.9");
}

}  // namespace

void AddTrainCommand(CLI::App& app, int argc, char** argv) {
  auto* cmd = app.add_subcommand(
      "train",
      "Train the unary pixel classifier (textons + randomised forest, or with --kind fcn a "
      "small fully convolutional network) on labelled images "
      "(--images/--labels), on a Semap dataset with ground-truth labels (--dataset), or on a "
      "project's hand labels (--dataset PROJECT --labels annotations)");
  struct Args {
    std::string images, labels, dataset, labelset, out, frames = "0:";
    int frame_step = 1;
    bool gt_depth = false;
    double camera_height_m = 1.65;
    SegmentationOptions options;
    std::string command;
  };
  auto args = std::make_shared<Args>();
  args->command = JoinCommandLine(argc, argv);
  cmd->add_option("--images", args->images, "folder of training images")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--labels", args->labels,
                  "with --images: folder of label PNGs named like the images (index or palette "
                  "colours); with --dataset: the labels to train on, gt (default) | annotations "
                  "(the project's hand labels) | project (its labels stage) | a labels folder");
  cmd->add_option("--dataset", args->dataset,
                  "Semap dataset with ground-truth labels, or a project (its dataset)");
  cmd->add_option("--labelset", args->labelset,
                  "label set (resources/labels); default for --dataset: its ground truth's");
  cmd->add_option("--out", args->out, "model file to write")->required();
  cmd->add_option("--frames", args->frames, "--dataset frame range A:B (B exclusive)")
      ->capture_default_str();
  cmd->add_option("--frame-step", args->frame_step, "--dataset: every N-th frame")
      ->capture_default_str();
  cmd->add_flag("--gt-depth", args->gt_depth,
                "--dataset: add 3D cues (depth, height, normal) from the ground-truth depth");
  cmd->add_option("--camera-height", args->camera_height_m,
                  "camera above the road plane for the height cue, metres")
      ->capture_default_str();
  AddSegmentationOptions(*cmd, args->options);
  cmd->callback([args] {
    const bool folders = !args->images.empty();
    if (folders == !args->dataset.empty()) {
      throw Error("give either --images DIR --labels DIR or --dataset DIR");
    }
    if (folders && args->labels.empty()) throw Error("--images and --labels go together");
    if (args->gt_depth && args->options.kind == UnaryKind::kNetwork) {
      throw Error("--gt-depth: the fcn unary takes no depth cues");
    }
    std::optional<Dataset> dataset;
    TrainingSet set;
    std::optional<LabelSet> labels;
    // A project: its dataset (or image folder), and its own label sources.
    std::optional<ProjectLayout> project;
    fs::path source = args->dataset;
    if (!folders && Project::Exists(args->dataset)) {
      project = ProjectLayout(args->dataset);
      source = json::StringOr(Project::Open(args->dataset).dataset(), "path", "", args->dataset);
    }
    const bool hand_labels = project && args->labels == "annotations";
    if (hand_labels && IsPlainImageFolder(source)) {
      // An image folder's hand labels: its images paired with the labelled ones.
      const auto kept = AnnotationLabelSet(*project);
      labels = LabelSet::Load(!args->labelset.empty() ? args->labelset : kept.value_or(""));
      set = TrainingSetFromFolders(source, project->AnnotationLabelsDir(), *labels, true);
    } else if (folders) {
      if (args->labelset.empty()) throw Error("--labelset NAME is required with --images");
      labels = LabelSet::Load(args->labelset);
      set = TrainingSetFromFolders(args->images, args->labels, *labels);
    } else {
      dataset = Dataset::Open(source);
      // The label set: given, else the hand labels', else the ground truth's.
      std::optional<std::string> set_name;
      if (!args->labelset.empty()) set_name = args->labelset;
      if (!set_name && hand_labels) set_name = AnnotationLabelSet(*project);
      if (!set_name) set_name = dataset->gt_label_set();
      if (!set_name) throw Error(dataset->root(), "has no ground-truth labels to train on");
      labels = LabelSet::Load(*set_name);
      DatasetTrainingOptions o;
      if (!args->labels.empty() && args->labels != "gt") {
        o.labels =
            ResolveLabelSource(args->labels, project ? project->dir() : fs::path(), *dataset);
      }
      o.use_depth = args->gt_depth;
      o.camera_height_m = args->camera_height_m;
      o.frame_step = args->frame_step;
      std::tie(o.first_frame, o.end_frame) = ParseFrameRange(args->frames);
      set = TrainingSetFromDataset(*dataset, *labels, o);
    }
    TerminalProgress progress;
    SegmentationModel model = SegmentationModel::Train(set, *labels, args->options, progress);
    model.RecordCommand(args->command);
    model.Save(args->out);
    nlohmann::json summary = model.info();
    summary["model"] = args->out;
    summary["label_set"] = model.label_set();
    summary["uses_depth"] = model.uses_depth();
    if (model.kind() == UnaryKind::kForest) summary["nodes"] = model.forest().nodes().size();
    std::printf("%s\n", summary.dump(2).c_str());
  });
}

void AddLabelCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "label",
      "Label images with a trained unary classifier and the image CRF: OUT/index/<stem>.png "
      "(ids), OUT/color/<stem>.png and OUT/scores/<stem>.npz (the classifier's per-pixel class "
      "probabilities); a dataset's frames are named %06d and scored against its ground truth "
      "(OUT/evaluation.json)");
  struct Args {
    std::string dataset, model, out, depth, frames = "0:";
    bool gt_depth = false;
    LabelSequenceOptions options;
  };
  auto args = std::make_shared<Args>();
  args->options.crf = LabelSequenceOptions::Crf::kNone;
  cmd->add_option("DATASET", args->dataset, "dataset (see 'semap info') or a folder of images")
      ->required();
  cmd->add_option("--model", args->model, "model from 'semap train'")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "output folder")->required();
  cmd->add_option("--frames", args->frames, "frame range A:B (B exclusive)")->capture_default_str();
  cmd->add_flag("--gt-depth", args->gt_depth, "3D cues from the dataset's ground-truth depth");
  cmd->add_option("--depth", args->depth, "3D cues from depth maps DIR/%06d.pfm (metres)")
      ->check(CLI::ExistingDirectory);
  AddLabellingOptions(*cmd, args->options, "");
  cmd->callback([cmd, args] {
    const SegmentationModel model = SegmentationModel::Load(args->model);
    const LabelSet labels = LabelSet::Load(model.label_set());
    model.CheckLabelSet(labels, args->model);
    UseModelCrf(*cmd, "", model, args->options);
    if (!args->depth.empty() && args->gt_depth) throw Error("give --depth or --gt-depth, not both");
    LabelSequenceOptions& options = args->options;
    std::tie(options.first_frame, options.end_frame) = ParseFrameRange(args->frames);
    const fs::path out = args->out;
    TerminalProgress progress;
    nlohmann::json summary;
    if (IsPlainImageFolder(args->dataset)) {
      if (args->gt_depth || !args->depth.empty()) {
        throw Error(args->dataset, "a plain image folder has no calibration for 3D cues");
      }
      summary = LabelImageFolder(model, args->dataset, options, out, progress);
    } else {
      const Dataset dataset = Dataset::Open(args->dataset);
      options.gt_depth = args->gt_depth;
      if (!args->depth.empty()) options.depth_dir = args->depth;
      summary = LabelSequence(dataset, model, options, out, progress).ToJson();
    }
    summary["label_set"] = model.label_set();
    summary["crf"] = CrfModeName(options.crf);
    summary["out"] = out.string();
    std::printf("%s\n", summary.dump(2).c_str());
  });
}

}  // namespace semap::app
