#include "segmentation/segmentation_model.h"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <opencv2/core.hpp>
#include <random>
#include <string>

#include "core/error.h"

namespace semap {

void SegmentationOptions::Check() const {
  auto fail = [](const std::string& what) { throw Error("segmentation options: " + what); };
  if (!(class_balance >= 0 && class_balance <= 1)) fail("class_balance must be in [0, 1]");
  if (kind == UnaryKind::kNetwork) {
    network.Check();
    return;
  }
  if (num_textons < 2 || num_textons > 256) fail("num_textons must be in 2..256");
  if (features.cell_px < 1 || features.cell_px > 64) fail("cell_px must be in 1..64");
  if (features.orientation_bins < 0 || features.orientation_bins > 16) {
    fail("orientation_bins must be in 0..16");
  }
  if (texton_images < 1) fail("texton_images must be at least 1");
  if (texton_samples < num_textons) fail("texton_samples must be at least num_textons");
  if (pixels_per_image < 1) fail("pixels_per_image must be at least 1");
  forest.Check();
  if (NumContextChannels(num_textons, features, true) > 256) fail("too many context channels");
}

nlohmann::json SegmentationOptions::ToJson() const {
  if (kind == UnaryKind::kNetwork) {
    return {{"kind", kUnaryKindNames.Name(kind)},
            {"class_balance", class_balance},
            {"mirror", mirror},
            {"seed", seed},
            {"network", network.ToJson()}};
  }
  return {{"kind", kUnaryKindNames.Name(kind)},
          {"num_textons", num_textons},
          {"cell_px", features.cell_px},
          {"normalise", features.normalise},
          {"orientation_bins", features.orientation_bins},
          {"texton_images", texton_images},
          {"texton_samples", texton_samples},
          {"pixels_per_image", pixels_per_image},
          {"mirror", mirror},
          {"class_balance", class_balance},
          {"seed", seed},
          {"forest", forest.ToJson()}};
}

void CheckClassWeighting(double class_weighting, const std::string& context) {
  if (!(class_weighting >= 0 && class_weighting <= kMaxClassWeighting)) {
    throw Error(context + ": the class weighting must be in [0, " +
                std::to_string(static_cast<int>(kMaxClassWeighting)) + "]");
  }
}

void ModelCrf::Check() const {
  ImageCrfOptions options;
  for (const FittedCrfParameter& p : kFittedCrfParameters) {
    options.*p.options_field = static_cast<float>(this->*p.model_field);
  }
  options.Check();
  CheckClassWeighting(class_weighting, "fitted CRF");
}

void SegmentationModel::SetCrf(std::optional<ModelCrf> crf) {
  if (crf) crf->Check();
  crf_ = std::move(crf);
}

std::vector<float> SegmentationModel::BoundaryCosts(double exponent) const {
  const auto training = info_.find("training");
  if (exponent == 0.0 || training == info_.end() || !training->contains("class_samples")) {
    return {};
  }
  const auto counts = (*training)["class_samples"].get<std::vector<double>>();
  if (counts.size() != class_names_.size()) return {};
  double total = 0.0;
  for (const double c : counts) total += c;
  std::vector<float> costs(counts.size(), 1.0F);
  for (std::size_t c = 0; c < counts.size(); ++c) {
    if (counts[c] > 0 && total > 0) {
      const double share = static_cast<double>(counts.size()) * counts[c] / total;
      costs[c] = static_cast<float>(std::min(1.0, std::pow(share, exponent)));
    }
  }
  return costs;
}

void SegmentationModel::CheckLabelSet(const LabelSet& labels, const std::string& source) const {
  bool same = labels.name() == label_set_ && labels.num_classes() == num_classes();
  for (int c = 0; same && c < num_classes(); ++c) {
    same = labels.classes()[c].name == class_names_[c];
  }
  if (!same) {
    throw Error(source, "label set '" + labels.name() + "' (" +
                            std::to_string(labels.num_classes()) +
                            " classes) does not match the model's label set '" + label_set_ +
                            "' (" + std::to_string(num_classes()) + " classes)");
  }
}

void CheckTrainingImage(const TrainingImage& t, const LabelSet& labels) {
  if (t.image.empty()) throw Error(t.source, "empty training image");
  if (t.image.type() != CV_8UC3 && t.image.type() != CV_8UC1) {
    throw Error(t.source, "training image must be 8-bit BGR or grey");
  }
  if (t.labels.size() != t.image.size()) {
    throw Error(t.source, "label image of " + std::to_string(t.labels.cols) + "x" +
                              std::to_string(t.labels.rows) + " does not match the " +
                              std::to_string(t.image.cols) + "x" + std::to_string(t.image.rows) +
                              " image");
  }
  if (t.labels.type() != CV_8UC1) throw Error(t.source, "label image must be CV_8UC1 ids");
  const int void_id = labels.has_void() ? labels.void_id() : -1;
  for (int y = 0; y < t.labels.rows; ++y) {
    const uint8_t* l = t.labels.ptr<uint8_t>(y);
    for (int x = 0; x < t.labels.cols; ++x) {
      if (!labels.IsClass(l[x]) && l[x] != void_id) {
        throw Error(t.source, "label id " + std::to_string(l[x]) + " at (" + std::to_string(x) +
                                  ", " + std::to_string(y) + ") is not in label set '" +
                                  labels.name() + "'");
      }
    }
  }
}

namespace {

// The mirror image of a training image, depth cues included.
TrainingImage Mirrored(TrainingImage t) {
  cv::flip(t.image, t.image, 1);
  cv::flip(t.labels, t.labels, 1);
  if (t.depth) {
    cv::flip(t.depth->depth_m, t.depth->depth_m, 1);
    t.depth->camera.cx = t.image.cols - 1 - t.depth->camera.cx;
  }
  t.source += " (mirrored)";
  return t;
}

// Raw filter responses of up to options.texton_images images, for k-means.
cv::Mat SampleFilterResponses(const TrainingSet& set, const SegmentationOptions& options,
                              Progress& progress) {
  const int n = std::min(set.size, options.texton_images);
  const int per_image = (options.texton_samples + n - 1) / n;
  cv::Mat samples(n * per_image, kNumFilters, CV_32F);
  progress.BeginStage("textons", n);
  std::atomic<bool> failed{false};
  std::string error;
#pragma omp parallel for schedule(dynamic, 1)
  for (int i = 0; i < n; ++i) {
    if (failed) continue;
    try {
      const TrainingImage t = set.load(static_cast<int>(static_cast<int64_t>(i) * set.size / n));
      if (t.image.type() != CV_8UC3 && t.image.type() != CV_8UC1) {
        throw Error(t.source, "training image must be 8-bit BGR or grey");
      }
      const cv::Mat r = ComputeFilterResponses(t.image, options.features.normalise);
      std::mt19937 rng(options.seed + static_cast<uint32_t>(i));
      std::uniform_int_distribution<int> px(0, r.cols - 1), py(0, r.rows - 1);
      for (int s = 0; s < per_image; ++s) {
        const float* v = r.ptr<float>(py(rng)) + static_cast<std::size_t>(px(rng)) * kNumFilters;
        std::copy(v, v + kNumFilters, samples.ptr<float>(i * per_image + s));
      }
    } catch (const std::exception& e) {
#pragma omp critical(semap_segmentation_error)
      if (!failed.exchange(true)) error = e.what();
    }
    if (!progress.TryAdvance()) failed = true;
  }
  progress.ThrowIfCancelled();
  if (failed) throw Error(error);
  progress.EndStage();
  return samples;
}

}  // namespace

SegmentationModel SegmentationModel::Train(const TrainingSet& set, const LabelSet& labels,
                                           const SegmentationOptions& options, Progress& progress) {
  options.Check();
  if (set.size <= 0) throw Error("segmentation training: no training images");
  const auto start = std::chrono::steady_clock::now();
  SegmentationModel model;
  model.label_set_ = labels.name();
  for (const Label& l : labels.classes()) model.class_names_.push_back(l.name);
  if (options.kind == UnaryKind::kNetwork) {
    nlohmann::json statistics;
    model.network_ = Network::Train(
        set, labels, {options.network, options.class_balance, options.mirror, options.seed},
        progress, statistics);
    model.info_ = {{"options", options.ToJson()}, {"training", statistics}};
    return model;
  }
  model.features_ = options.features;
  model.textons_ = TextonDictionary::Learn(SampleFilterResponses(set, options, progress),
                                           options.num_textons, options.seed);

  // The images the forest learns from: every training image, then the mirrors.
  TrainingSet all = set;
  if (options.mirror) {
    all.size = 2 * set.size;
    all.load = [&set](int i) {
      return i < set.size ? set.load(i) : Mirrored(set.load(i - set.size));
    };
  }
  TrainingSamples data;
  data.num_classes = labels.num_classes();
  data.images.resize(all.size);
  std::vector<std::vector<TrainingSamples::Sample>> samples(all.size);
  std::vector<std::vector<float>> points(all.size);
  std::vector<int> has_depth(all.size, 0);
  progress.BeginStage("features", all.size);
  std::atomic<bool> failed{false};
  std::string error;
#pragma omp parallel for schedule(dynamic, 1)
  for (int i = 0; i < all.size; ++i) {
    if (failed) continue;
    try {
      const TrainingImage t = all.load(i);
      CheckTrainingImage(t, labels);
      has_depth[i] = t.depth.has_value() ? 1 : 0;
      FeatureStack f =
          ComputeFeatures(t.image, model.textons_, options.features, t.depth ? &*t.depth : nullptr);
      std::vector<int> labelled;
      for (int y = 0; y < t.labels.rows; ++y) {
        const uint8_t* l = t.labels.ptr<uint8_t>(y);
        for (int x = 0; x < t.labels.cols; ++x) {
          if (labels.IsClass(l[x])) labelled.push_back(y * t.labels.cols + x);
        }
      }
      std::mt19937 rng(options.seed * 31U + static_cast<uint32_t>(i));
      const int take = std::min<int>(options.pixels_per_image, static_cast<int>(labelled.size()));
      for (int s = 0; s < take; ++s) {  // partial Fisher-Yates: distinct pixels
        std::swap(labelled[s], labelled[std::uniform_int_distribution<int>(
                                   s, static_cast<int>(labelled.size()) - 1)(rng)]);
        const int x = labelled[s] % t.labels.cols, y = labelled[s] / t.labels.cols;
        samples[i].push_back({i, static_cast<int16_t>(x / options.features.cell_px),
                              static_cast<int16_t>(y / options.features.cell_px),
                              t.labels.at<uint8_t>(y, x)});
        const float* p = f.PointAt(x, y);
        points[i].insert(points[i].end(), p, p + f.point_channels);
      }
      data.images[i] = std::move(f.context);
    } catch (const std::exception& e) {
#pragma omp critical(semap_segmentation_error)
      if (!failed.exchange(true)) error = e.what();
    }
    if (!progress.TryAdvance()) failed = true;
  }
  progress.ThrowIfCancelled();
  if (failed) throw Error(error);
  progress.EndStage();

  const int depth_images = static_cast<int>(std::count(has_depth.begin(), has_depth.end(), 1));
  if (depth_images != 0 && depth_images != all.size) {
    // Counted among the originals: a mirror has its original's depth.
    throw Error("segmentation training: " + std::to_string(depth_images / (all.size / set.size)) +
                " of " + std::to_string(set.size) +
                " training images have depth; give depth for all images or for none");
  }
  model.uses_depth_ = depth_images > 0;
  data.point_channels = kNumPointChannelsNoDepth + (model.uses_depth_ ? kNumDepthCues : 0);
  data.context_channels =
      NumContextChannels(options.num_textons, options.features, model.uses_depth_);
  for (int i = 0; i < all.size; ++i) {
    data.samples.insert(data.samples.end(), samples[i].begin(), samples[i].end());
    data.point.insert(data.point.end(), points[i].begin(), points[i].end());
  }

  std::vector<double> count(data.num_classes, 0.0);
  for (const auto& s : data.samples) count[s.label] += 1;
  data.class_weight.assign(data.num_classes, 0.0F);
  const double n = static_cast<double>(data.samples.size());
  for (int c = 0; c < data.num_classes; ++c) {
    if (count[c] > 0) {
      data.class_weight[c] = static_cast<float>(std::pow(count[c] / n, -options.class_balance));
    }
  }
  model.forest_ = Forest::Train(data, options.forest, progress);

  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  model.info_ = {{"options", options.ToJson()},
                 {"training",
                  {{"images", set.size},
                   {"samples", data.samples.size()},
                   {"class_samples", count},
                   {"seconds", seconds},
                   {"threads", omp_get_max_threads()}}}};
  return model;
}

}  // namespace semap
