// `semap eval-labels`: predicted label images against ground truth (eval/label_folders.h).
#include <cstdio>
#include <string>

#include "commands.h"
#include "core/label_set.h"
#include "eval/label_folders.h"
#include "io/atomic_file.h"
#include "io/dataset.h"
#include "io/frame_labels.h"
#include "io/json_fields.h"
#include "io/project.h"
#include "terminal_progress.h"

namespace semap::app {

void AddEvalLabelsCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "eval-labels",
      "Accuracy of predicted label images against ground truth, paired by file stem: pooled "
      "confusion matrix, per-class recall/precision/IoU, global accuracy, class-average recall "
      "and mean IoU (void ground truth ignored)");
  struct Args {
    std::string gt, pred, labelset, pred_labelset, out, project;
    bool allow_missing = false, by_drive = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("--gt", args->gt,
                  "folder of ground-truth label images: index PNGs (8-bit class ids) or colour "
                  "PNGs of the label set's palette; with --project also annotations | labels | "
                  "recursive | gt")
      ->required();
  cmd->add_option("--pred", args->pred,
                  "folder of predicted label images (index or colour); with --project also "
                  "annotations | labels | recursive | gt")
      ->required();
  cmd->add_option("--project", args->project,
                  "a project whose label sources --gt and --pred may name, e.g. --gt "
                  "annotations --pred labels (hand labels against the labels stage)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--labelset", args->labelset, "label set of the ground truth, e.g. camvid11")
      ->required();
  cmd->add_option("--pred-labelset", args->pred_labelset,
                  "label set of the predictions when it differs; mapped to the ground truth's "
                  "through resources/labels/mappings");
  cmd->add_option("--out", args->out, "write the figures and the confusion matrix as JSON");
  cmd->add_flag("--allow-missing", args->allow_missing,
                "score the frames that have a prediction instead of failing on the others");
  cmd->add_flag("--by-drive", args->by_drive,
                "also score each drive alone, a drive being the stem's prefix before its first "
                "'_' (CamVid: 0001TP, 0006R0, 0016E5, Seq05VD): a table of one line per drive");
  cmd->callback([args] {
    const LabelSet gt_set = LabelSet::Load(args->labelset);
    const LabelSet pred_set =
        args->pred_labelset.empty() ? gt_set : LabelSet::Load(args->pred_labelset);
    std::filesystem::path gt = args->gt, pred = args->pred;
    if (!args->project.empty()) {
      std::optional<Dataset> dataset;
      const auto path =
          json::StringOr(Project::Open(args->project).dataset(), "path", "", args->project);
      if (!path.empty() && !IsPlainImageFolder(path)) dataset = Dataset::Open(path);
      gt = LabelImageFolder(args->gt, args->project, dataset ? &*dataset : nullptr);
      pred = LabelImageFolder(args->pred, args->project, dataset ? &*dataset : nullptr);
    }
    TerminalProgress progress;
    const LabelFolderScores scores = EvaluateLabelFolders(
        gt, pred, gt_set, pred_set, args->allow_missing, args->by_drive, progress);
    std::printf("%s", scores.matrix.ToTable().c_str());
    if (args->by_drive) {
      std::vector<std::pair<std::string, const ConfusionMatrix*>> rows;
      for (const auto& [drive, matrix] : scores.drives) rows.emplace_back(drive, &matrix);
      rows.emplace_back("all", &scores.matrix);
      std::printf("\n%s", SummaryTable(rows).c_str());
    }
    if (!scores.missing.empty()) {
      std::printf("%zu ground-truth frames without a prediction were skipped\n",
                  scores.missing.size());
    }
    if (scores.unmatched > 0) {
      std::printf("%zu predictions without ground truth were ignored\n", scores.unmatched);
    }
    if (!args->out.empty()) {
      nlohmann::json j = scores.matrix.ToJson();
      j["gt_dir"] = gt.string();
      j["pred_dir"] = pred.string();
      j["pred_label_set"] = pred_set.name();
      j["missing_predictions"] = scores.missing;
      j["unmatched_predictions"] = scores.unmatched;
      if (args->by_drive) {
        for (const auto& [drive, matrix] : scores.drives) j["drives"][drive] = matrix.ToJson();
      }
      WriteTextFileAtomically(args->out, j.dump(2) + "\n");
      std::printf("wrote %s\n", args->out.c_str());
    }
  });
}

}  // namespace semap::app
