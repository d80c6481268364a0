// `semap crf`: the image CRF (contrast-sensitive Potts + Robust P^N, alpha-expansion) over
// per-pixel class scores from `semap label` or from any external model (.npy/.npz,
// docs/file-formats.md), writing the labels beside the unary-only ones.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "cli_options.h"
#include "commands.h"
#include "core/error.h"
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
    double class_weighting = kDefaultClassWeighting;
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
                  "the Potts boundaries (see --class-weighting), and its fitted CRF parameters "
                  "(semap set-crf) replace the defaults of the options not given")
      ->check(CLI::ExistingFile);
  cmd->add_option("--class-weighting", args->class_weighting,
                  "with --model: boundaries of class c cost min(1, (K f_c)^x) (0 = plain Potts)")
      ->capture_default_str();
  AddImageCrfOptions(*cmd, args->crf, "");
  cmd->callback([cmd, args] {
    const LabelSet labels = LabelSet::Load(args->labelset);
    if (args->mode == "potts") args->crf.segmentations.clear();
    if (!args->model.empty()) {
      const SegmentationModel model = SegmentationModel::Load(args->model);
      model.CheckLabelSet(labels, args->model);
      UseModelCrf(*cmd, "", model, args->mode == "pn", args->crf, args->class_weighting);
      if (args->crf.boundary_costs.empty()) {
        args->crf.boundary_costs = model.BoundaryCosts(args->class_weighting);
      }
    }
    TerminalProgress progress;
    const nlohmann::json summary =
        CrfImageFolder(args->images, args->scores, labels, args->crf, args->out, progress);
    std::printf("%d images, alpha-expansion %.3f s per image (one core each)\n",
                summary["images"].get<int>(), summary["expansion_s_per_image"].get<double>());
  });
}

void AddSetCrfCommand(CLI::App& app, int argc, char** argv) {
  auto* cmd = app.add_subcommand(
      "set-crf",
      "Save image CRF parameters fitted for a segmentation model's scores in the model file "
      "(e.g. by scripts/crf_by_drive.py); semap crf --model, semap label and semap run's labels "
      "stage then take them for the options they are not given");
  struct Args {
    std::string model, out, terms = "pn";
    bool clear = false;
    ModelCrf given;  ///< the values given on the command line
    std::string fitted_on, command;
  };
  auto args = std::make_shared<Args>();
  args->command = JoinCommandLine(argc, argv);
  cmd->add_option("MODEL", args->model, "model file of `semap train`")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "write the model here instead of over MODEL");
  cmd->add_option("--crf", args->terms,
                  "the terms they were fitted with: potts (pairwise only) or pn (pairwise + "
                  "Robust P^N)")
      ->check(CLI::IsMember({"potts", "pn"}))
      ->capture_default_str();
  for (const FittedCrfParameter& parameter : kFittedCrfParameters) {
    cmd->add_option("--" + std::string(parameter.option), args->given.*parameter.model_field,
                    "semap crf's --" + std::string(parameter.option) +
                        " (not given: the model's saved value for the same terms, else the "
                        "built-in default)");
  }
  cmd->add_option("--class-weighting", args->given.class_weighting,
                  "semap crf's --class-weighting (not given: as above)");
  cmd->add_option("--fitted-on", args->fitted_on,
                  "how the parameters were chosen, in words (kept in the model)");
  cmd->add_flag("--clear", args->clear, "remove the model's fitted CRF parameters instead");
  cmd->callback([cmd, args] {
    SegmentationModel model = SegmentationModel::Load(args->model);
    const bool pn = args->terms == "pn";
    if (args->clear) {
      model.SetCrf(std::nullopt);
    } else {
      ModelCrf fit = model.crf() && model.crf()->pn == pn ? *model.crf() : ModelCrf{.pn = pn};
      for (const FittedCrfParameter& parameter : kFittedCrfParameters) {
        if (cmd->count("--" + std::string(parameter.option)) > 0) {
          fit.*parameter.model_field = args->given.*parameter.model_field;
        }
      }
      if (cmd->count("--class-weighting") > 0) fit.class_weighting = args->given.class_weighting;
      if (cmd->count("--fitted-on") > 0) fit.fitted_on = args->fitted_on;
      fit.command = args->command;
      try {
        model.SetCrf(fit);
      } catch (const Error& e) {
        throw Error(std::string("set-crf: ") + e.what());
      }
    }
    model.Save(args->out.empty() ? args->model : args->out);
    std::printf("%s\n", model.crf() ? json::Write(*model.crf()).dump(2).c_str() : "no fitted CRF");
  });
}

}  // namespace semap::app
