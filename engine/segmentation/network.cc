// The network unary (network.h): options, data and the training loop. The network itself runs
// in libtorch behind fcn_torch.h.
#include "segmentation/network.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/error.h"
#include "segmentation/fcn_torch.h"
#include "segmentation/segmentation_model.h"

namespace semap {
namespace {

constexpr uint8_t kIgnored = 255;

// A training image at network resolution.
struct Sample {
  cv::Mat image;   // CV_8UC3
  cv::Mat labels;  // CV_8UC1 class ids, kIgnored where void
};

cv::Mat ToBgr(const cv::Mat& image) {
  if (image.type() == CV_8UC3) return image;
  cv::Mat bgr;
  cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

cv::Size Scaled(cv::Size s, double scale) {
  return {std::max(1, static_cast<int>(std::lround(s.width * scale))),
          std::max(1, static_cast<int>(std::lround(s.height * scale)))};
}

// NetworkOptions::photometric's jitter of one 8-bit BGR crop, in place.
void Jitter(cv::Mat& bgr, double strength, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-strength, strength);
  const double gamma = u(rng) * std::numbers::ln2;
  cv::Mat lut(1, 256, CV_8UC3);
  for (int c = 0; c < 3; ++c) {
    const double g = std::exp(gamma + 0.25 * u(rng) * std::numbers::ln2);
    for (int v = 0; v < 256; ++v) {
      lut.at<cv::Vec3b>(v)[c] = cv::saturate_cast<uint8_t>(255 * std::pow(v / 255.0, g));
    }
  }
  cv::LUT(bgr, lut, bgr);
  cv::Mat grey, grey3;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(grey, grey3, cv::COLOR_GRAY2BGR);
  const double saturation = 1 + u(rng);
  cv::Mat jittered;
  cv::addWeighted(bgr, saturation, grey3, 1 - saturation, 0, jittered, CV_16S);
  const uint64_t noise_seed = rng();
  const double noise_sd = std::abs(u(rng)) * 10;
  cv::Mat noise(bgr.size(), CV_16SC3);
  cv::RNG(noise_seed).fill(noise, cv::RNG::NORMAL, 0, noise_sd);
  jittered += noise;
  jittered.convertTo(bgr, CV_8U);
}

}  // namespace

void NetworkOptions::Check() const {
  auto fail = [](const std::string& what) { throw Error("network options: " + what); };
  if (width < 4 || width > 128) fail("width must be in 4..128");
  if (!(scale > 0 && scale <= 1)) fail("scale must be in (0, 1]");
  if (steps < 1) fail("steps must be at least 1");
  if (!(max_minutes > 0)) fail("max_minutes must be positive");
  if (batch < 1 || batch > 256) fail("batch must be in 1..256");
  if (crop_width < 16 || crop_height < 16) fail("the crop must be at least 16x16");
  if (!(learning_rate > 0 && learning_rate < 1)) fail("learning_rate must be in (0, 1)");
  if (!(weight_decay >= 0 && weight_decay < 1)) fail("weight_decay must be in [0, 1)");
  if (!(photometric >= 0 && photometric <= 0.9)) fail("photometric must be in [0, 0.9]");
}

void NetworkInference::Check() const {
  if (scales.empty()) throw Error("network inference: give at least one test scale");
  for (const double s : scales) {
    if (!(s >= 0.25 && s <= 2)) {
      throw Error(cv::format("network inference: test scale %g is outside [0.25, 2]", s));
    }
  }
}

nlohmann::json NetworkOptions::ToJson() const {
  return {{"width", width},
          {"scale", scale},
          {"steps", steps},
          {"max_minutes", max_minutes},
          {"batch", batch},
          {"crop", {crop_width, crop_height}},
          {"learning_rate", learning_rate},
          {"weight_decay", weight_decay},
          {"photometric", photometric}};
}

Network::Network(int width, int num_classes, double scale)
    : width_(width),
      num_classes_(num_classes),
      scale_(scale),
      net_(std::make_shared<fcn::Net>(width, num_classes)) {}

Network::Network(int width, int num_classes, double scale, const std::vector<float>& parameters,
                 const std::string& source)
    : Network(width, num_classes, scale) {
  const int64_t expected = net_->NumParameters();
  if (static_cast<int64_t>(parameters.size()) != expected) {
    throw Error(source, "network has " + std::to_string(parameters.size()) +
                            " parameters; its architecture (width " + std::to_string(width) + ", " +
                            std::to_string(num_classes) + " classes) has " +
                            std::to_string(expected));
  }
  if (!std::all_of(parameters.begin(), parameters.end(),
                   [](float v) { return std::isfinite(v); })) {
    throw Error(source, "network has a parameter that is not finite");
  }
  net_->SetParameters(parameters);
}

int64_t Network::NumParameters(int width, int num_classes) {
  return fcn::Net(width, num_classes).NumParameters();
}

std::vector<float> Network::Parameters() const { return net_->Parameters(); }

ClassScores Network::Predict(const cv::Mat& image, const NetworkInference& inference) const {
  if (image.empty() || (image.type() != CV_8UC3 && image.type() != CV_8UC1)) {
    throw Error("network: image must be a non-empty 8-bit BGR or grey image");
  }
  inference.Check();
  const cv::Mat bgr = ToBgr(image);
  ClassScores scores(image.cols, image.rows, num_classes_);
  const int type = CV_32FC(num_classes_);
  cv::Mat sum(image.rows, image.cols, type, scores.p.data());  // a view of `scores`
  std::vector<float> pass(inference.scales.size() > 1 ? scores.p.size() : 0);
  for (std::size_t i = 0; i < inference.scales.size(); ++i) {
    const double to_network = scale_ * inference.scales[i];
    cv::Mat small;
    cv::resize(bgr, small, Scaled(image.size(), to_network), 0, 0,
               to_network < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    float* out = i == 0 ? scores.p.data() : pass.data();
    net_->Predict(small.data, small.rows, small.cols, image.rows, image.cols, out);
    if (i > 0) sum += cv::Mat(image.rows, image.cols, type, out);
  }
  if (inference.scales.size() > 1) sum *= 1.0 / static_cast<double>(inference.scales.size());
  return scores;
}

Network Network::Train(const TrainingSet& set, const LabelSet& labels,
                       const NetworkTraining& options, Progress& progress,
                       nlohmann::json& statistics) {
  const NetworkOptions& o = options.network;
  o.Check();
  if (set.size <= 0) throw Error("network training: no training images");
  const auto start = std::chrono::steady_clock::now();
  const int nc = labels.num_classes();

  // Every image at network resolution, once; labelled pixels counted at full resolution.
  std::vector<Sample> samples(set.size);
  std::vector<double> class_pixels(nc, 0.0);
  progress.BeginStage("images", set.size);
  for (int i = 0; i < set.size; ++i) {
    const TrainingImage t = set.load(i);
    CheckTrainingImage(t, labels);
    if (t.depth) throw Error(t.source, "the network unary takes no depth cues");
    cv::Mat ids = t.labels.clone();
    for (int y = 0; y < ids.rows; ++y) {
      uint8_t* l = ids.ptr<uint8_t>(y);
      for (int x = 0; x < ids.cols; ++x) {
        if (labels.IsClass(l[x])) {
          class_pixels[l[x]] += 1;
        } else {
          l[x] = kIgnored;
        }
      }
    }
    const cv::Size size = Scaled(t.image.size(), o.scale);
    cv::resize(ToBgr(t.image), samples[i].image, size, 0, 0, cv::INTER_AREA);
    cv::resize(ids, samples[i].labels, size, 0, 0, cv::INTER_NEAREST);
    progress.Advance();
  }
  progress.EndStage();

  // Median-frequency class weights, softened by the class-balance power.
  const double total = std::accumulate(class_pixels.begin(), class_pixels.end(), 0.0);
  if (total == 0) throw Error("network training: no labelled pixel in the training images");
  std::vector<double> present;
  for (const double c : class_pixels) {
    if (c > 0) present.push_back(c / total);
  }
  std::nth_element(present.begin(), present.begin() + present.size() / 2, present.end());
  const double median = present[present.size() / 2];
  std::vector<float> weights(nc, 1.0F);
  for (int c = 0; c < nc; ++c) {
    if (class_pixels[c] > 0) {
      weights[c] = static_cast<float>(
          std::pow(std::min(10.0, median / (class_pixels[c] / total)), options.class_balance));
    }
  }

  fcn::Net::Seed(options.seed);  // the initial weights
  Network net(o.width, nc, o.scale);
  net.net_->BeginTraining(weights, o.learning_rate, o.weight_decay);
  std::mt19937 rng(options.seed);
  std::vector<int> order(set.size);
  std::iota(order.begin(), order.end(), 0);
  std::size_t next = order.size();
  std::vector<double> losses;
  const double budget_s = o.max_minutes * 60;
  bool out_of_time = false;

  progress.BeginStage("network", o.steps);
  for (int step = 0; step < o.steps; ++step) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (elapsed > budget_s) {
      out_of_time = true;
      break;
    }
    // A batch: the next images of a shuffled order, all at one random scale of 0.8-1.25,
    // cropped at random to one size, each flipped with probability 1/2 and jittered.
    std::vector<int> batch;
    for (int b = 0; b < std::min(o.batch, set.size); ++b) {
      if (next == order.size()) {
        std::shuffle(order.begin(), order.end(), rng);
        next = 0;
      }
      batch.push_back(order[next++]);
    }
    const double s = std::uniform_real_distribution<double>(0.8, 1.25)(rng);
    std::vector<cv::Mat> images, ids;
    int crop_w = o.crop_width, crop_h = o.crop_height;
    for (const int i : batch) {
      const cv::Size size = Scaled(samples[i].image.size(), s);
      images.emplace_back();
      ids.emplace_back();
      cv::resize(samples[i].image, images.back(), size, 0, 0, cv::INTER_LINEAR);
      cv::resize(samples[i].labels, ids.back(), size, 0, 0, cv::INTER_NEAREST);
      crop_w = std::min(crop_w, size.width);
      crop_h = std::min(crop_h, size.height);
    }
    // The crops stacked into one contiguous block: images n x h x w x 3, labels n x h x w.
    const int n = static_cast<int>(batch.size());
    cv::Mat crops(n * crop_h, crop_w, CV_8UC3), crop_labels(n * crop_h, crop_w, CV_8UC1);
    for (int b = 0; b < n; ++b) {
      const int x0 = std::uniform_int_distribution<int>(0, images[b].cols - crop_w)(rng);
      const int y0 = std::uniform_int_distribution<int>(0, images[b].rows - crop_h)(rng);
      const cv::Rect from(x0, y0, crop_w, crop_h), to(0, b * crop_h, crop_w, crop_h);
      cv::Mat image = crops(to), label = crop_labels(to);
      if (options.mirror && std::bernoulli_distribution(0.5)(rng)) {
        cv::flip(images[b](from), image, 1);
        cv::flip(ids[b](from), label, 1);
      } else {
        images[b](from).copyTo(image);
        ids[b](from).copyTo(label);
      }
      if (o.photometric > 0) Jitter(image, o.photometric, rng);
    }
    const double rate = o.learning_rate * 0.5 * (1 + std::cos(std::numbers::pi * step / o.steps));
    losses.push_back(
        net.net_->Step(crops.data, crop_labels.data, kIgnored, n, crop_h, crop_w, rate));
    if (!std::isfinite(losses.back())) {
      throw Error("network training diverged at step " + std::to_string(step + 1) +
                  " (the loss is not finite); try a lower --learning-rate");
    }
    if (!progress.TryAdvance()) break;
  }
  progress.ThrowIfCancelled();
  progress.EndStage();
  net.net_->EndTraining();

  const auto mean_loss = [&](std::size_t from, std::size_t to) {
    return to > from ? std::accumulate(losses.begin() + from, losses.begin() + to, 0.0) /
                           static_cast<double>(to - from)
                     : 0.0;
  };
  const std::size_t k = std::min<std::size_t>(100, losses.size() / 2);
  statistics = {
      {"images", set.size},
      {"steps", losses.size()},
      {"stopped", out_of_time ? "max_minutes" : "steps"},
      {"seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()},
      {"threads", fcn::Net::Threads()},
      {"parameters", net.net_->NumParameters()},
      {"first_loss", mean_loss(0, k)},
      {"last_loss", mean_loss(losses.size() - k, losses.size())},
      {"class_samples", class_pixels},
      {"class_weights", weights}};
  return net;
}

}  // namespace semap
