#include "segmentation/image_folder.h"

#include <numeric>
#include <vector>

#include "core/error.h"
#include "core/parallel.h"
#include "io/atomic_file.h"
#include "io/class_scores.h"
#include "io/frame_labels.h"
#include "io/image_io.h"
#include "io/label_image.h"

namespace semap {
namespace fs = std::filesystem;

nlohmann::json LabelImageFolder(const SegmentationModel& model, const fs::path& images_dir,
                                const LabelSequenceOptions& options, const fs::path& out,
                                Progress& progress) {
  if (model.uses_depth()) {
    throw Error(images_dir, "the model uses 3D cues, which a plain image folder cannot give");
  }
  options.Check();
  const LabelSet labels = LabelSet::Load(model.label_set());
  const std::vector<fs::path> images = ListImageFiles(images_dir);
  const int end = options.end_frame < 0 ? static_cast<int>(images.size())
                                        : std::min<int>(options.end_frame, images.size());
  if (options.first_frame >= end) throw Error(images_dir, "the frame range selects no images");
  for (const fs::path& dir : {LabelIndexDir(out), LabelColorDir(out), ClassScoresDir(out)}) {
    EnsureWritableDir(dir);
  }
  std::vector<int> order(end - options.first_frame);
  std::iota(order.begin(), order.end(), options.first_frame);
  std::vector<double> classify_s(MaxParallelThreads()), crf_s(MaxParallelThreads());
  progress.BeginStage("label", static_cast<int64_t>(order.size()));
  ParallelFrames(order, progress, [&](int i, int thread) {
    const ImageLabelling l =
        LabelImage(model, ReadImage(images[i], ImageMode::kColor), nullptr, options);
    WriteImageLabelling(out, images[i].stem().string(), l, labels, options.scores_encoding);
    classify_s[thread] += l.classify_s;
    crf_s[thread] += l.crf_s;
  });
  progress.EndStage();
  const double n = static_cast<double>(order.size());
  return {{"images", order.size()},
          {"classify_ms_per_image",
           1000 * std::accumulate(classify_s.begin(), classify_s.end(), 0.0) / n},
          {"crf_ms_per_image", 1000 * std::accumulate(crf_s.begin(), crf_s.end(), 0.0) / n}};
}

nlohmann::json CrfImageFolder(const fs::path& images_dir, const fs::path& scores_dir,
                              const LabelSet& labels, const ImageCrfOptions& options,
                              const fs::path& out, Progress& progress) {
  options.Check();
  const std::vector<fs::path> images = ListImageFiles(images_dir);
  const auto scores = FilesByStem(scores_dir, {".npz", ".npy"});
  std::vector<std::pair<fs::path, fs::path>> pairs;
  for (const fs::path& image : images) {
    const auto it = scores.find(image.stem().string());
    if (it == scores.end()) throw Error(image, "has no class scores in " + scores_dir.string());
    pairs.emplace_back(image, it->second);
  }
  EnsureWritableDir(LabelIndexDir(out));
  EnsureWritableDir(LabelColorDir(out));
  progress.BeginStage("crf", static_cast<int64_t>(pairs.size()));
  std::vector<nlohmann::json> frames(pairs.size());
  // Images in parallel, each CRF on one thread: the benchmarks quote the one-core time.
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
    const ImageCrfResult r = LabelImageCrf(s, bgr, options);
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
                            {"label_set", labels.name()},
                            {"crf", options.segmentations.empty() ? "potts" : "pn"},
                            {"expansion_s_per_image", expansion_s / pairs.size()},
                            {"frames", frames}};
  WriteTextFileAtomically(out / "crf.json", summary.dump(2));
  return summary;
}

}  // namespace semap
