// `semap crf`: the image CRF (contrast-sensitive Potts + Robust P^N, alpha-expansion) over
// per-pixel class scores from `semap label` or from any external model (.npy/.npz,
// docs/file-formats.md), writing the labels beside the unary-only ones.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>

#include "cli_options.h"
#include "commands.h"
#include "core/error.h"
#include "core/label_set.h"
#include "core/parallel.h"
#include "io/atomic_file.h"
#include "io/class_scores.h"
#include "io/frame_labels.h"
#include "io/image_io.h"
#include "io/label_image.h"
#include "segmentation/image_crf.h"
#include "terminal_progress.h"

namespace semap::app {
namespace fs = std::filesystem;

namespace {

// The class-score files of `dir` (.npz or .npy) by stem.
std::map<std::string, fs::path> ScoresByStem(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw Error(dir, "is not a folder");
  std::map<std::string, fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string ext = entry.path().extension().string();
    if (ext == ".npz" || ext == ".npy") files[entry.path().stem().string()] = entry.path();
  }
  return files;
}

}  // namespace

void AddCrfCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "crf",
      "Image CRF over class scores: IMAGES/<stem>.png + SCORES/<stem>.npz -> "
      "OUT/index/<stem>.png (ids), OUT/color/<stem>.png, OUT/crf.json (energies, times)");
  struct Args {
    std::string images, scores, out, labelset, mode = "pn";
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
  AddImageCrfOptions(*cmd, args->crf, "");
  cmd->callback([args] {
    const LabelSet labels = LabelSet::Load(args->labelset);
    if (args->mode == "potts") args->crf.segmentations.clear();
    args->crf.Check();
    const std::vector<fs::path> images = ListImageFiles(args->images);
    const auto scores = ScoresByStem(args->scores);
    std::vector<std::pair<fs::path, fs::path>> pairs;
    for (const fs::path& image : images) {
      const auto it = scores.find(image.stem().string());
      if (it == scores.end()) throw Error(image, "has no class scores in " + args->scores);
      pairs.emplace_back(image, it->second);
    }
    const fs::path out = args->out;
    EnsureWritableDir(out / "index");
    EnsureWritableDir(out / "color");

    TerminalProgress progress;
    progress.BeginStage("crf", static_cast<int64_t>(pairs.size()));
    std::vector<nlohmann::json> frames(pairs.size());
    // Frames in parallel, each CRF on one thread: the benchmarks quote the one-core time.
    std::vector<int> order(pairs.size());
    std::iota(order.begin(), order.end(), 0);
    ParallelFrames(order, progress, [&](int k, int) {
      const cv::Mat bgr = ReadImage(pairs[k].first, ImageMode::kColor);
      const ClassScores s = ReadClassScores(pairs[k].second, labels.num_classes());
      if (s.width != bgr.cols || s.height != bgr.rows) {
        throw Error(pairs[k].second, "scores are " + std::to_string(s.width) + "x" +
                                         std::to_string(s.height) + " but the image is " +
                                         std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows));
      }
      const ImageCrfResult r = LabelImageCrf(s, bgr, args->crf);
      const std::string stem = pairs[k].first.stem().string();
      WriteImage(LabelIndexPath(out, stem), r.labels);
      WriteImage(LabelColorPath(out, stem), ColorizeLabels(r.labels, labels));
      frames[k] = {{"image", pairs[k].first.filename().string()},
                   {"energy_unary_argmin", r.expansion.initial_energy},
                   {"energy", r.expansion.final_energy},
                   {"sweeps", r.expansion.sweeps},
                   {"cliques", r.cliques},
                   {"segmentation_s", r.segmentation_seconds},
                   {"build_s", r.build_seconds},
                   {"expansion_s", r.expansion.seconds}};
    });
    progress.EndStage();
    double expansion_s = 0.0;
    for (const auto& f : frames) expansion_s += f["expansion_s"].get<double>();
    nlohmann::json summary = {{"images", pairs.size()},
                              {"label_set", args->labelset},
                              {"crf", args->mode},
                              {"expansion_s_per_image", expansion_s / pairs.size()},
                              {"frames", frames}};
    WriteTextFileAtomically(out / "crf.json", summary.dump(2));
    std::printf("%zu images, alpha-expansion %.3f s per image (one core each)\n", pairs.size(),
                expansion_s / pairs.size());
  });
}

}  // namespace semap::app
