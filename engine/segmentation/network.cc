// The network unary (network.h), the only file that includes libtorch.
#include "segmentation/network.h"

#include <omp.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <numbers>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/error.h"
#include "segmentation/segmentation_model.h"

namespace semap {
namespace {

namespace nn = torch::nn;
namespace F = torch::nn::functional;

// conv 3x3 (no bias) -> batch norm -> ReLU, appended to `s`.
void AddBlock(nn::Sequential& s, int in, int out, int dilation = 1, int stride = 1) {
  s->push_back(nn::Conv2d(nn::Conv2dOptions(in, out, 3)
                              .stride(stride)
                              .padding(dilation)
                              .dilation(dilation)
                              .bias(false)));
  s->push_back(nn::BatchNorm2d(out));
  s->push_back(nn::ReLU(nn::ReLUOptions().inplace(true)));
}

torch::Tensor ResizeLike(const torch::Tensor& x, const torch::Tensor& like) {
  return F::interpolate(x, F::InterpolateFuncOptions()
                               .size(std::vector<int64_t>{like.size(2), like.size(3)})
                               .mode(torch::kBilinear)
                               .align_corners(false));
}

}  // namespace

struct Network::Impl : nn::Module {
  Impl(int w, int classes) {
    // libtorch's own default is one thread per physical core; Semap's is OpenMP's
    // (OMP_NUM_THREADS, else every logical core), as in the other stages.
    static std::once_flag threads;
    std::call_once(threads, [] { torch::set_num_threads(std::max(1, omp_get_max_threads())); });
    AddBlock(e1, 3, w, 1, 2);  // 1/2
    AddBlock(e1, w, w);
    AddBlock(e2, w, 2 * w, 1, 2);  // 1/4
    AddBlock(e2, 2 * w, 2 * w);
    AddBlock(e3, 2 * w, 4 * w, 1, 2);  // 1/8
    AddBlock(e3, 4 * w, 4 * w);
    for (const int d : {2, 4, 8, 16}) AddBlock(context, 4 * w, 4 * w, d);
    AddBlock(d2, 4 * w + 2 * w, 2 * w);
    AddBlock(d1, 2 * w + w, w);
    out = nn::Conv2d(nn::Conv2dOptions(w, classes, 1));
    register_module("e1", e1);
    register_module("e2", e2);
    register_module("e3", e3);
    register_module("context", context);
    register_module("d2", d2);
    register_module("d1", d1);
    register_module("out", out);
  }

  // Class scores at half the input's resolution.
  torch::Tensor forward(const torch::Tensor& x) {
    const torch::Tensor a = e1->forward(x);
    torch::Tensor b = e2->forward(a);
    const torch::Tensor c = context->forward(e3->forward(b));
    b = d2->forward(torch::cat({ResizeLike(c, b), b}, 1));
    return out->forward(d1->forward(torch::cat({ResizeLike(b, a), a}, 1)));
  }

  // Every float parameter and buffer (batch-norm statistics), in registration order.
  std::vector<torch::Tensor> Tensors() {
    std::vector<torch::Tensor> all = parameters();
    for (const torch::Tensor& b : buffers()) {
      if (b.scalar_type() == torch::kFloat) all.push_back(b);
    }
    return all;
  }

  nn::Sequential e1, e2, e3, context, d2, d1;
  nn::Conv2d out{nullptr};
};

namespace {

// [N, 3, H, W] float images of 8-bit values, normalised per image and channel.
torch::Tensor Normalise(const torch::Tensor& images) {
  const torch::Tensor x = images / 255.0;
  const torch::Tensor mean = x.mean({2, 3}, true);
  const torch::Tensor sd = x.std({2, 3}, true, true) + 1e-3;
  return (x - mean) / sd;
}

// A BGR image as a [3, H, W] float tensor (a copy).
torch::Tensor ImageTensor(const cv::Mat& bgr) {
  cv::Mat c = bgr.isContinuous() ? bgr : bgr.clone();
  return torch::from_blob(c.data, {c.rows, c.cols, 3}, torch::kUInt8)
      .permute({2, 0, 1})
      .to(torch::kFloat);
}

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

constexpr uint8_t kIgnored = 255;

// A training image at network resolution.
struct Sample {
  cv::Mat image;   // CV_8UC3
  cv::Mat labels;  // CV_8UC1 class ids, kIgnored where void
};

constexpr int64_t kIgnoreIndex = -100;  // torch's cross_entropy default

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
}

nlohmann::json NetworkOptions::ToJson() const {
  return {{"width", width},
          {"scale", scale},
          {"steps", steps},
          {"max_minutes", max_minutes},
          {"batch", batch},
          {"crop", {crop_width, crop_height}},
          {"learning_rate", learning_rate},
          {"weight_decay", weight_decay}};
}

Network::Network(int width, int num_classes, double scale)
    : width_(width),
      num_classes_(num_classes),
      scale_(scale),
      impl_(std::make_shared<Impl>(width, num_classes)) {}

Network::Network(int width, int num_classes, double scale, const std::vector<float>& parameters,
                 const std::string& source)
    : Network(width, num_classes, scale) {
  const int64_t expected = NumParameters(width, num_classes);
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
  torch::NoGradGuard no_grad;
  std::size_t at = 0;
  for (torch::Tensor& t : impl_->Tensors()) {
    const auto n = static_cast<std::size_t>(t.numel());
    t.copy_(torch::from_blob(const_cast<float*>(parameters.data() + at), t.sizes(), torch::kFloat));
    at += n;
  }
  impl_->eval();
}

int64_t Network::NumParameters(int width, int num_classes) {
  Impl impl(width, num_classes);
  int64_t n = 0;
  for (const torch::Tensor& t : impl.Tensors()) n += t.numel();
  return n;
}

std::vector<float> Network::Parameters() const {
  std::vector<float> all;
  for (const torch::Tensor& t : impl_->Tensors()) {
    const torch::Tensor c = t.detach().contiguous();
    all.insert(all.end(), c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
  }
  return all;
}

ClassScores Network::Predict(const cv::Mat& image) const {
  if (image.empty() || (image.type() != CV_8UC3 && image.type() != CV_8UC1)) {
    throw Error("network: image must be a non-empty 8-bit BGR or grey image");
  }
  cv::Mat small;
  cv::resize(ToBgr(image), small, Scaled(image.size(), scale_), 0, 0, cv::INTER_AREA);
  torch::NoGradGuard no_grad;
  const torch::Tensor logits = impl_->forward(Normalise(ImageTensor(small).unsqueeze(0)));
  const torch::Tensor p =
      torch::softmax(F::interpolate(logits, F::InterpolateFuncOptions()
                                                .size(std::vector<int64_t>{image.rows, image.cols})
                                                .mode(torch::kBilinear)
                                                .align_corners(false)),
                     1)[0]
          .permute({1, 2, 0})
          .contiguous();
  ClassScores scores(image.cols, image.rows, num_classes_);
  std::copy_n(p.data_ptr<float>(), scores.p.size(), scores.p.data());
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

  torch::manual_seed(options.seed);
  Network net(o.width, nc, o.scale);
  Impl& model = *net.impl_;
  model.train();
  torch::optim::AdamW optimiser(
      model.parameters(), torch::optim::AdamWOptions(o.learning_rate).weight_decay(o.weight_decay));
  const torch::Tensor class_weights = torch::tensor(weights);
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
    for (auto& group : optimiser.param_groups()) {
      static_cast<torch::optim::AdamWOptions&>(group.options())
          .lr(o.learning_rate * 0.5 * (1 + std::cos(std::numbers::pi * step / o.steps)));
    }
    // A batch: the next images of a shuffled order, all at one random scale of 0.8-1.25,
    // cropped at random to one size, each flipped with probability 1/2.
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
    std::vector<torch::Tensor> xs, ys;
    for (std::size_t b = 0; b < batch.size(); ++b) {
      const int x0 = std::uniform_int_distribution<int>(0, images[b].cols - crop_w)(rng);
      const int y0 = std::uniform_int_distribution<int>(0, images[b].rows - crop_h)(rng);
      const cv::Rect r(x0, y0, crop_w, crop_h);
      cv::Mat image = images[b](r).clone(), label = ids[b](r).clone();
      if (options.mirror && std::bernoulli_distribution(0.5)(rng)) {
        cv::flip(image, image, 1);
        cv::flip(label, label, 1);
      }
      xs.push_back(ImageTensor(image));
      torch::Tensor y =
          torch::from_blob(label.data, {crop_h, crop_w}, torch::kUInt8).to(torch::kLong);
      ys.push_back(torch::where(y == kIgnored, torch::full_like(y, kIgnoreIndex), y));
    }
    const torch::Tensor x = Normalise(torch::stack(xs));
    const torch::Tensor y = torch::stack(ys);
    const torch::Tensor logits = ResizeLike(model.forward(x), x);
    const torch::Tensor loss = F::cross_entropy(
        logits, y, F::CrossEntropyFuncOptions().weight(class_weights).ignore_index(kIgnoreIndex));
    optimiser.zero_grad();
    loss.backward();
    optimiser.step();
    losses.push_back(loss.item<double>());
    if (!std::isfinite(losses.back())) {
      throw Error("network training diverged at step " + std::to_string(step + 1) +
                  " (the loss is not finite); try a lower --learning-rate");
    }
    if (!progress.TryAdvance()) break;
  }
  progress.ThrowIfCancelled();
  progress.EndStage();
  model.eval();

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
      {"threads", torch::get_num_threads()},
      {"parameters", NumParameters(o.width, nc)},
      {"first_loss", mean_loss(0, k)},
      {"last_loss", mean_loss(losses.size() - k, losses.size())},
      {"class_samples", class_pixels},
      {"class_weights", weights}};
  return net;
}

}  // namespace semap
