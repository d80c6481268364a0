// The libtorch side of the network unary (fcn_torch.h), the only file that includes libtorch.
// C++17 (see fcn_torch.h).
#include "segmentation/fcn_torch.h"

#include <omp.h>
#include <torch/torch.h>

#include <algorithm>
#include <cstring>
#include <mutex>

namespace semap::fcn {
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

torch::Tensor Resize(const torch::Tensor& x, int64_t height, int64_t width) {
  return F::interpolate(x, F::InterpolateFuncOptions()
                               .size(std::vector<int64_t>{height, width})
                               .mode(torch::kBilinear)
                               .align_corners(false));
}

torch::Tensor ResizeLike(const torch::Tensor& x, const torch::Tensor& like) {
  return Resize(x, like.size(2), like.size(3));
}

// [N, 3, H, W] float images of 8-bit values, normalised per image and channel.
torch::Tensor Normalise(const torch::Tensor& images) {
  const torch::Tensor x = images / 255.0;
  const torch::Tensor mean = x.mean({2, 3}, true);
  const torch::Tensor sd = x.std({2, 3}, true, true) + 1e-3;
  return (x - mean) / sd;
}

// n BGR images (n x h x w x 3) as a normalised [n, 3, h, w] float tensor.
torch::Tensor Images(const uint8_t* bgr, int n, int h, int w) {
  return Normalise(torch::from_blob(const_cast<uint8_t*>(bgr), {n, h, w, 3}, torch::kUInt8)
                       .permute({0, 3, 1, 2})
                       .to(torch::kFloat));
}

}  // namespace

struct Net::Impl : nn::Module {
  Impl(int w, int classes) {
    // libtorch's own default is one thread per physical core; Semap's is OpenMP's, as in the
    // other stages.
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
  std::unique_ptr<torch::optim::AdamW> optimiser;
  torch::Tensor class_weights;
};

Net::Net(int width, int num_classes) : impl_(std::make_shared<Impl>(width, num_classes)) {
  impl_->eval();
}

int64_t Net::NumParameters() const {
  int64_t n = 0;
  for (const torch::Tensor& t : impl_->Tensors()) n += t.numel();
  return n;
}

std::vector<float> Net::Parameters() const {
  std::vector<float> all;
  for (const torch::Tensor& t : impl_->Tensors()) {
    const torch::Tensor c = t.detach().contiguous();
    all.insert(all.end(), c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
  }
  return all;
}

void Net::SetParameters(const std::vector<float>& values) {
  torch::NoGradGuard no_grad;
  std::size_t at = 0;
  for (torch::Tensor& t : impl_->Tensors()) {
    t.copy_(torch::from_blob(const_cast<float*>(values.data() + at), t.sizes(), torch::kFloat));
    at += static_cast<std::size_t>(t.numel());
  }
}

void Net::Predict(const uint8_t* bgr, int height, int width, int out_height, int out_width,
                  float* out) const {
  torch::NoGradGuard no_grad;
  const torch::Tensor logits = impl_->forward(Images(bgr, 1, height, width));
  const torch::Tensor p =
      torch::softmax(Resize(logits, out_height, out_width), 1)[0].permute({1, 2, 0}).contiguous();
  std::memcpy(out, p.data_ptr<float>(), static_cast<std::size_t>(p.numel()) * sizeof(float));
}

void Net::Seed(uint32_t seed) { torch::manual_seed(seed); }

void Net::BeginTraining(const std::vector<float>& class_weights, double learning_rate,
                        double weight_decay) {
  impl_->train();
  impl_->optimiser = std::make_unique<torch::optim::AdamW>(
      impl_->parameters(), torch::optim::AdamWOptions(learning_rate).weight_decay(weight_decay));
  impl_->class_weights = torch::tensor(class_weights);
}

double Net::Step(const uint8_t* bgr, const uint8_t* labels, uint8_t ignored, int n, int height,
                 int width, double learning_rate) {
  for (auto& group : impl_->optimiser->param_groups()) {
    static_cast<torch::optim::AdamWOptions&>(group.options()).lr(learning_rate);
  }
  const torch::Tensor x = Images(bgr, n, height, width);
  const torch::Tensor ids =
      torch::from_blob(const_cast<uint8_t*>(labels), {n, height, width}, torch::kUInt8)
          .to(torch::kLong);
  constexpr int64_t kIgnoreIndex = -100;
  const torch::Tensor y = torch::where(ids == ignored, torch::full_like(ids, kIgnoreIndex), ids);
  const torch::Tensor loss = F::cross_entropy(
      ResizeLike(impl_->forward(x), x), y,
      F::CrossEntropyFuncOptions().weight(impl_->class_weights).ignore_index(kIgnoreIndex));
  impl_->optimiser->zero_grad();
  loss.backward();
  impl_->optimiser->step();
  return loss.item<double>();
}

void Net::EndTraining() {
  impl_->optimiser.reset();
  impl_->eval();
}

int Net::Threads() { return torch::get_num_threads(); }

}  // namespace semap::fcn
