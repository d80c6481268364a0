// `semap crf`: the image CRF (contrast-sensitive Potts + Robust P^N, alpha-expansion) over
// per-pixel class scores from `semap label` or from any external model (.npy/.npz,
// docs/file-formats.md), writing the labels beside the unary-only ones.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "cli_options.h"
#include "commands.h"
#include "core/label_set.h"
#include "segmentation/image_folder.h"
#include "segmentation/segmentation_model.h"
#include "terminal_progress.h"

namespace semap::app {

void AddCrfCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "crf",
      "Image CRF over class scores: IMAGES/<stem>.png + SCORES/<stem>.npz -> "
      "OUT/index/<stem>.png (ids), OUT/color/<stem>.png, OUT/crf.json (energies, times)");
  struct Args {
    std::string images, scores, out, labelset, mode = "pn", model;
    double class_weighting = 1.5;
    ImageCrfOptions crf;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("IMAGES", args->images, "folder of the colour images")->required();
  cmd->add_option("--scores", args->scores, "folder of <stem>.npz/.npy class scores")->required();
  cmd->add_option("--labelset", args->labelset, "label set of the scores (e.g. camvid11)")
      ->required();
  cmd->add_option("--out", args->out, "output folder")->required();
  cmd->add_option("--crf", args->mode, "terms: potts (pairwise only) or pn (pairwise + Robust P^N)")
      ->check(CLI::IsMember({"potts", "pn"}))
      ->capture_default_str();
  cmd->add_option("--model", args->model,
                  "segmentation model that made the scores: its training class frequencies weight "
                  "the Potts boundaries (see --class-weighting)");
  cmd->add_option("--class-weighting", args->class_weighting,
                  "with --model: boundaries of class c cost min(1, (K f_c)^x) (0 = plain Potts)")
      ->capture_default_str();
  AddImageCrfOptions(*cmd, args->crf, "");
  cmd->callback([args] {
    const LabelSet labels = LabelSet::Load(args->labelset);
    if (args->mode == "potts") args->crf.segmentations.clear();
    if (!args->model.empty() && args->crf.boundary_costs.empty()) {
      const SegmentationModel model = SegmentationModel::Load(args->model);
      model.CheckLabelSet(labels, args->model);
      args->crf.boundary_costs = model.BoundaryCosts(args->class_weighting);
    }
    TerminalProgress progress;
    const nlohmann::json summary =
        CrfImageFolder(args->images, args->scores, labels, args->crf, args->out, progress);
    std::printf("%d images, alpha-expansion %.3f s per image (one core each)\n",
                summary["images"].get<int>(), summary["expansion_s_per_image"].get<double>());
  });
}

}  // namespace semap::app
