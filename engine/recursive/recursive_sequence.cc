#include "recursive/recursive_sequence.h"

#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/class_scores.h"
#include "io/frame_labels.h"
#include "io/image_io.h"
#include "io/json_fields.h"
#include "io/label_image.h"
#include "io/pfm.h"
#include "io/project.h"
#include "stereo/depth_sequence.h"

namespace semap {
namespace fs = std::filesystem;
namespace {

int EndFrame(const Dataset& dataset, int first, int end) {
  const int last = end < 0 ? dataset.size() : std::min(end, dataset.size());
  if (first < 0 || first >= last) throw Error(dataset.root(), "empty frame range");
  return last;
}

cv::Mat LoadDepth(const Dataset& dataset, const RecursiveDepthSource& source, const Frame& frame) {
  if (source.dir) return ReadPfm(DepthMapPath(*source.dir, frame.index));
  if (frame.gt_depth.empty()) {
    throw Error(dataset.frames()[frame.index].left, "frame has no ground-truth depth");
  }
  return frame.gt_depth;
}

Frame LoadColourFrame(const Dataset& dataset, int index, bool ground_truth) {
  Frame frame = dataset.LoadFrame(index, FrameParts{true, false, ground_truth});
  if (frame.left.type() != CV_8UC3) {
    throw Error(dataset.frames()[index].left, "the recursive labeller needs colour images");
  }
  return frame;
}

// Per node: the majority class of its superpixel's pixels (-1 below `min_purity` or void) and
// the pixel count, sampled at the feature stride.
struct NodeTruth {
  std::vector<int> label;
  std::vector<int> pixels;
};

NodeTruth TruthOfNodes(const FrameLabelling& labelling, const cv::Mat& gt, int num_labels,
                       int stride, double min_purity) {
  const int count = labelling.superpixels.count;
  std::vector<int> votes(static_cast<std::size_t>(count) * (num_labels + 1), 0);
  for (int y = 0; y < gt.rows; y += stride) {
    const int* s = labelling.superpixels.labels.ptr<int>(y);
    const std::uint8_t* g = gt.ptr<std::uint8_t>(y);
    for (int x = 0; x < gt.cols; x += stride) {
      const int l = g[x] < num_labels ? g[x] : num_labels;
      ++votes[static_cast<std::size_t>(s[x]) * (num_labels + 1) + l];
    }
  }
  NodeTruth truth;
  for (int i = 0; i < labelling.nodes.size(); ++i) {
    const int* v =
        &votes[static_cast<std::size_t>(labelling.nodes.superpixel[i]) * (num_labels + 1)];
    int total = 0, best = 0;
    for (int l = 0; l <= num_labels; ++l) total += v[l];
    for (int l = 1; l < num_labels; ++l) {
      if (v[l] > v[best]) best = l;
    }
    truth.label.push_back(total > 0 && v[best] >= min_purity * total ? best : -1);
    truth.pixels.push_back(total);
  }
  return truth;
}

LabelMapping GroundTruthMapping(const Dataset& dataset, const LabelSet& target) {
  if (!dataset.has_gt_labels() || !dataset.gt_label_set()) {
    throw Error(dataset.root(), "has no ground-truth labels");
  }
  return LabelMapping::Load(LabelSet::Load(*dataset.gt_label_set()), target);
}

double Accuracy(const FrameLabelling& labelling, const NodeTruth& truth) {
  double right = 0, total = 0;
  for (int i = 0; i < labelling.nodes.size(); ++i) {
    if (truth.label[i] < 0) continue;
    total += truth.pixels[i];
    if (labelling.labels[i] == truth.label[i]) right += truth.pixels[i];
  }
  return total > 0 ? right / total : 0.0;
}

}  // namespace

void RecursiveTrainOptions::Check() const {
  labeller.Check();
  if (k < 1 || k > 64) throw Error("k must be in [1, 64]");
  if (step < 1) throw Error("training frame step must be >= 1");
  if (!(min_purity > 0) || min_purity > 1) throw Error("min purity must be in (0, 1]");
}

RecursiveModel TrainRecursiveModel(const Dataset& dataset, const RecursiveDepthSource& depth,
                                   const RecursiveTrainOptions& options, nlohmann::json& report,
                                   Progress& progress) {
  options.Check();
  const LabelSet labels = LabelSet::Load("object4");
  const LabelMapping mapping = GroundTruthMapping(dataset, labels);
  const int end = EndFrame(dataset, options.first_frame, options.end_frame);
  RecursiveModel model;
  model.label_set = labels.name();
  model.num_labels = labels.num_classes();
  model.feature_set = options.feature_set;
  model.k = options.k;
  model.class_counts.assign(model.num_labels, 0);

  struct TrainFrame {
    FrameLabelling labelling;
    NodeTruth truth;
  };
  std::vector<TrainFrame> frames;
  std::vector<int> frame_of_sample;
  const int stride = options.labeller.features.stride;
  progress.BeginStage("recursive-train",
                      (end - options.first_frame + options.step - 1) / options.step);
  for (int f = options.first_frame; f < end; f += options.step) {
    const Frame frame = LoadColourFrame(dataset, f, true);
    if (frame.gt_labels.empty()) {
      progress.Advance();
      continue;
    }
    TrainFrame t;
    t.labelling.superpixels = ComputeSuperpixels(frame.left, options.labeller.superpixels);
    t.labelling.nodes =
        ComputeFrameNodes(frame.left, LoadDepth(dataset, depth, frame), dataset.rig().left,
                          t.labelling.superpixels, options.labeller.features);
    t.truth = TruthOfNodes(t.labelling, mapping.Apply(frame.gt_labels), model.num_labels, stride,
                           options.min_purity);
    for (int i = 0; i < t.labelling.nodes.size(); ++i) {
      if (t.truth.label[i] < 0) continue;
      model.samples.push_back(t.labelling.nodes.features[i]);
      model.labels.push_back(static_cast<std::uint8_t>(t.truth.label[i]));
      ++model.class_counts[t.truth.label[i]];
      frame_of_sample.push_back(static_cast<int>(frames.size()));
    }
    frames.push_back(std::move(t));
    progress.Advance();
  }
  progress.EndStage();
  if (model.samples.empty()) throw Error(dataset.root(), "no training superpixel with 3D points");

  report = {{"frames", frames.size()},
            {"samples", model.samples.size()},
            {"feature_set", FeatureSetName(model.feature_set)},
            {"k", model.k}};
  for (int l = 0; l < model.num_labels; ++l) {
    report["class_samples"][labels.at(l).name] = model.class_counts[l];
  }
  if (options.tune_pairwise && frames.size() >= 2) {
    // Fit the k-NN on the even frames and score single-frame MAP on the odd ones, so that no
    // superpixel is its own nearest neighbour.
    RecursiveModel fit = model;
    fit.samples.clear();
    fit.labels.clear();
    fit.class_counts.assign(model.num_labels, 0);
    for (std::size_t s = 0; s < model.samples.size(); ++s) {
      if (frame_of_sample[s] % 2 != 0) continue;
      fit.samples.push_back(model.samples[s]);
      fit.labels.push_back(model.labels[s]);
      ++fit.class_counts[model.labels[s]];
    }
    RecursiveLabeller labeller(fit, options.labeller);
    const KnnClassifier knn(fit, options.labeller.knn_approximation);
    for (std::size_t f = 1; f < frames.size(); f += 2) {
      FrameLabelling& l = frames[f].labelling;
      l.unary_posterior.resize(static_cast<std::size_t>(l.nodes.size()) * fit.num_labels);
      for (int i = 0; i < l.nodes.size(); ++i) {
        knn.Posterior(l.nodes.features[i],
                      {l.unary_posterior.data() + static_cast<std::size_t>(i) * fit.num_labels,
                       static_cast<std::size_t>(fit.num_labels)});
      }
    }
    const float grid[] = {0.0F, 0.25F, 0.5F, 1.0F, 2.0F, 4.0F};
    double best = -1;
    nlohmann::json search = nlohmann::json::array();
    for (float wc : grid) {
      for (float wm : grid) {
        fit.pairwise.colour_weight = wc;
        fit.pairwise.metric_weight = wm;
        double sum = 0;
        int count = 0;
        for (std::size_t f = 1; f < frames.size(); f += 2) {
          sum += Accuracy(labeller.SingleFrame(frames[f].labelling), frames[f].truth);
          ++count;
        }
        const double accuracy = sum / count;
        search.push_back({wc, wm, std::round(accuracy * 1e4) / 1e2});
        // Strictly better only, so ties keep the weaker smoothing met first.
        if (accuracy > best + 1e-9) {
          best = accuracy;
          model.pairwise.colour_weight = wc;
          model.pairwise.metric_weight = wm;
        }
      }
    }
    report["pairwise_search"] = {{"columns", {"colour_weight", "metric_weight", "accuracy_pct"}},
                                 {"rows", search}};
  }
  report["pairwise"] = {{"colour_weight", model.pairwise.colour_weight},
                        {"colour_scale", model.pairwise.colour_scale},
                        {"metric_weight", model.pairwise.metric_weight},
                        {"metric_scale", model.pairwise.metric_scale}};
  return model;
}

nlohmann::json RecursiveScores(const ConfusionMatrix& matrix) {
  auto pct = [](std::optional<double> v) -> nlohmann::json {
    if (!v) return nullptr;
    return std::round(*v * 1000) / 10;
  };
  nlohmann::json j;
  const std::vector<ClassLabelMetrics> per_class = matrix.PerClass();
  for (const ClassLabelMetrics& c : per_class) {
    std::optional<double> f1;
    if (c.recall && c.precision && *c.recall + *c.precision > 0) {
      f1 = 2 * *c.recall * *c.precision / (*c.recall + *c.precision);
    }
    j["classes"][c.name] = {
        {"recall_pct", pct(c.recall)}, {"precision_pct", pct(c.precision)}, {"f1_pct", pct(f1)}};
  }
  const LabelMetricsSummary s = matrix.Summary();
  j["global_pct"] = pct(s.global_accuracy);
  j["average_pct"] = pct(s.class_average_recall);
  j["pixels"] = s.pixels;
  return j;
}

nlohmann::json RecursiveRunSummary::ToJson() const {
  auto r2 = [](double v) { return std::round(v * 100) / 100; };
  return {{"frames", frames},
          {"fallbacks", fallbacks},
          {"mean_nodes", r2(mean_nodes)},
          {"ms_per_frame",
           {{"superpixels", r2(mean_ms.superpixels)},
            {"features", r2(mean_ms.features)},
            {"knn", r2(mean_ms.knn)},
            {"mst", r2(mean_ms.mst)},
            {"bp", r2(mean_ms.bp)},
            {"total", r2(mean_ms.total())}}},
          {"evaluation", evaluation}};
}

void RecursiveEvaluation::Merge(const RecursiveEvaluation& other) {
  const auto add = [](std::optional<ConfusionMatrix>& to, const std::optional<ConfusionMatrix>& m) {
    if (!m) return;
    if (to) {
      to->Merge(*m);
    } else {
      to = m;
    }
  };
  add(single, other.single);
  add(recursive, other.recursive);
  covered += other.covered;
  truth_pixels += other.truth_pixels;
}

nlohmann::json RecursiveEvaluation::Scores() const {
  if (truth_pixels <= 0 || !recursive) return nullptr;
  nlohmann::json j = {{"coverage_pct", std::round(1000.0 * covered / truth_pixels) / 10},
                      {"recursive", RecursiveScores(*recursive)}};
  if (single) j["single"] = RecursiveScores(*single);
  return j;
}

void RecursiveEvaluation::Write(const fs::path& file) const {
  nlohmann::json j = {{"covered_pixels", covered}, {"truth_pixels", truth_pixels}};
  if (recursive) j["recursive"] = recursive->ToJson();
  if (single) j["single"] = single->ToJson();
  WriteTextFileAtomically(file, j.dump(1) + "\n");
}

RecursiveEvaluation RecursiveEvaluation::Read(
    const fs::path& file, const std::function<std::string(const std::string&)>& rename) {
  const nlohmann::json j = json::ReadFile(file);
  RecursiveEvaluation e;
  try {
    e.covered = j.at("covered_pixels").get<std::int64_t>();
    e.truth_pixels = j.at("truth_pixels").get<std::int64_t>();
    for (const char* key : {"recursive", "single"}) {
      if (!j.contains(key)) continue;
      const LabelSet labels = LabelSet::Load(j[key].at("label_set").get<std::string>());
      (std::string(key) == "single" ? e.single : e.recursive) =
          ConfusionMatrix::FromJson(j[key], labels, file.string(), rename);
    }
  } catch (const nlohmann::json::exception& ex) {
    throw Error(file, std::string("malformed evaluation: ") + ex.what());
  }
  return e;
}

RecursiveRunSummary RunRecursiveLabelling(const Dataset& dataset, const RecursiveModel& model,
                                          const RecursiveDepthSource& depth,
                                          const std::vector<Pose>& poses, const std::set<int>& lost,
                                          const RecursiveRunOptions& options,
                                          const fs::path& out_dir, Progress& progress) {
  const int end = EndFrame(dataset, options.first_frame, options.end_frame);
  if (!poses.empty() && static_cast<int>(poses.size()) != dataset.size()) {
    throw Error(dataset.root(), "has " + std::to_string(dataset.size()) + " frames but " +
                                    std::to_string(poses.size()) + " poses were given");
  }
  const LabelSet labels = LabelSet::Load(model.label_set);
  if (labels.num_classes() != model.num_labels) {
    throw Error("the model's label count differs from label set " + model.label_set);
  }
  std::optional<LabelMapping> mapping;
  if (dataset.has_gt_labels() && dataset.gt_label_set()) {
    mapping = LabelMapping::Load(LabelSet::Load(*dataset.gt_label_set()), labels);
  }
  RecursiveLabeller labeller(model, options.labeller);
  EnsureWritableDir(out_dir / "index");
  EnsureWritableDir(out_dir / "color");
  if (options.write_marginals) EnsureWritableDir(out_dir / "scores");
  RecursiveEvaluation evaluation;
  ConfusionMatrix& single = evaluation.single.emplace(labels);
  ConfusionMatrix& recursive = evaluation.recursive.emplace(labels);
  std::int64_t& covered = evaluation.covered;
  std::int64_t& truth_pixels = evaluation.truth_pixels;
  RecursiveRunSummary summary;
  double nodes = 0;
  progress.BeginStage("recursive", end - options.first_frame);
  for (int f = options.first_frame; f < end; ++f) {
    progress.ThrowIfCancelled();
    const Frame frame = LoadColourFrame(dataset, f, mapping.has_value());
    const bool drive_start = f > options.first_frame && dataset.DriveRange(f).first == f;
    if (drive_start) labeller.Reset();  // an area's next drive: no history carries over
    std::optional<Pose> pose;
    if (!poses.empty() && !lost.contains(f)) pose = poses[f];
    const FrameLabelling result =
        labeller.Label(frame.left, LoadDepth(dataset, depth, frame), dataset.rig().left, pose);
    const bool scored = f >= options.scored.first && f < options.scored.second;
    if (f > options.first_frame && !drive_start && !result.used_previous && scored) {
      ++summary.fallbacks;  // a segment's context frames count in the neighbouring segments
    }
    const cv::Mat predicted = result.LabelImage(labels.void_id());
    const std::string stem = FrameStem(f);
    WriteImage(LabelIndexPath(out_dir, stem), predicted, 1);
    WriteImage(LabelColorPath(out_dir, stem), ColorizeLabels(predicted, labels), 1);
    if (options.write_marginals) {
      ClassScores scores(predicted.cols, predicted.rows, model.num_labels);
      scores.p = result.PixelMarginals(model.num_labels);
      WriteClassScores(ClassScoresPath(out_dir, stem), scores);
    }
    if (mapping && !frame.gt_labels.empty() && scored) {
      // The paper's "effective" ground truth: only where the labeller has 3D.
      cv::Mat gt = mapping->Apply(frame.gt_labels);
      const cv::Mat truth_mask = gt != labels.void_id();
      const cv::Mat covered_mask = truth_mask & (predicted != labels.void_id());
      truth_pixels += cv::countNonZero(truth_mask);
      covered += cv::countNonZero(covered_mask);
      gt.setTo(labels.void_id(), predicted == labels.void_id());
      recursive.Add(gt, predicted, stem);
      if (options.compare_single) {
        single.Add(gt,
                   result.used_previous ? labeller.SingleFrame(result).LabelImage(labels.void_id())
                                        : predicted,
                   stem);
      }
    }
    nodes += result.nodes.size();
    summary.mean_ms.superpixels += result.ms.superpixels;
    summary.mean_ms.features += result.ms.features;
    summary.mean_ms.knn += result.ms.knn;
    summary.mean_ms.mst += result.ms.mst;
    summary.mean_ms.bp += result.ms.bp;
    ++summary.frames;
    progress.Advance();
  }
  progress.EndStage();
  const double n = summary.frames;
  summary.mean_nodes = nodes / n;
  summary.mean_ms = {summary.mean_ms.superpixels / n, summary.mean_ms.features / n,
                     summary.mean_ms.knn / n, summary.mean_ms.mst / n, summary.mean_ms.bp / n};
  if (!options.compare_single) evaluation.single.reset();
  summary.outputs = {"index/", "color/", project_files::kSummary};
  if (truth_pixels > 0) {
    summary.evaluation = evaluation.Scores();
    evaluation.Write(out_dir / project_files::kEvaluation);
    summary.outputs.push_back(project_files::kEvaluation);
  }
  if (options.write_marginals) summary.outputs.insert(summary.outputs.begin() + 2, "scores/");
  WriteTextFileAtomically(out_dir / project_files::kSummary, summary.ToJson().dump(2) + "\n");
  return summary;
}

}  // namespace semap
