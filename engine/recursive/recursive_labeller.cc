#include "recursive/recursive_labeller.h"

#include <chrono>
#include <cmath>

#include "core/error.h"
#include "crf/energy.h"
#include "crf/tree_bp.h"
#include "recursive/spanning_tree.h"

namespace semap {
namespace {

using Clock = std::chrono::steady_clock;
double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Unaries are energies: -log of a probability floored at 1e-4 so every cost stays finite.
float Cost(float p) { return -std::log(std::max(p, 1e-4F)); }

}  // namespace

void RecursiveOptions::Check() const {
  superpixels.Check();
  features.Check();
  if (!(max_jump_m > 0) || !(max_jump_deg > 0)) throw Error("pose jump limits must be > 0");
  if (!(evidence_floor > 0) || !(evidence_floor < 1)) {
    throw Error("evidence floor must be in (0, 1)");
  }
  if (!(knn_approximation >= 0) || !std::isfinite(knn_approximation)) {
    throw Error("k-NN approximation must be finite and >= 0");
  }
}

cv::Mat FrameLabelling::LabelImage(std::uint8_t void_id) const {
  std::vector<std::uint8_t> of_superpixel(superpixels.count, void_id);
  for (int i = 0; i < nodes.size(); ++i) of_superpixel[nodes.superpixel[i]] = labels[i];
  cv::Mat out(superpixels.labels.size(), CV_8UC1);
  for (int y = 0; y < out.rows; ++y) {
    const int* s = superpixels.labels.ptr<int>(y);
    std::uint8_t* o = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < out.cols; ++x) o[x] = of_superpixel[s[x]];
  }
  return out;
}

std::vector<float> FrameLabelling::PixelMarginals(int num_labels) const {
  const cv::Mat& sp = superpixels.labels;
  std::vector<float> out(static_cast<std::size_t>(sp.rows) * sp.cols * num_labels, 0.0F);
  for (int y = 0; y < sp.rows; ++y) {
    const int* s = sp.ptr<int>(y);
    for (int x = 0; x < sp.cols; ++x) {
      const int node = nodes.node_of_superpixel[s[x]];
      if (node < 0) continue;
      std::copy_n(&marginals[static_cast<std::size_t>(node) * num_labels], num_labels,
                  &out[(static_cast<std::size_t>(y) * sp.cols + x) * num_labels]);
    }
  }
  return out;
}

RecursiveLabeller::RecursiveLabeller(const RecursiveModel& model, RecursiveOptions options)
    : model_(model), options_(options), knn_(model, options_.knn_approximation) {
  options_.Check();
  model_.pairwise.Check();
}

FrameLabelling RecursiveLabeller::Label(const cv::Mat& bgr, const cv::Mat& depth,
                                        const PinholeCamera& camera,
                                        const std::optional<Pose>& world_from_cam) {
  FrameLabelling out;
  auto start = Clock::now();
  out.superpixels = ComputeSuperpixels(bgr, options_.superpixels);
  out.ms.superpixels = MsSince(start);
  start = Clock::now();
  out.nodes = ComputeFrameNodes(bgr, depth, camera, out.superpixels, options_.features);
  out.ms.features = MsSince(start);
  start = Clock::now();
  const int L = model_.num_labels;
  out.unary_posterior.resize(static_cast<std::size_t>(out.nodes.size()) * L);
  for (int i = 0; i < out.nodes.size(); ++i) {
    knn_.Posterior(out.nodes.features[i],
                   {out.unary_posterior.data() + static_cast<std::size_t>(i) * L,
                    static_cast<std::size_t>(L)});
  }
  out.ms.knn = MsSince(start);

  const Previous* previous = nullptr;
  if (options_.recursive && previous_ && world_from_cam) {
    const Pose motion = previous_->world_from_cam.inverse() * *world_from_cam;
    if (motion.translation().norm() <= options_.max_jump_m &&
        RotationAngle(motion) * 180.0 / M_PI <= options_.max_jump_deg) {
      previous = &*previous_;
    }
  }
  Infer(out, previous, world_from_cam ? &*world_from_cam : nullptr);
  if (world_from_cam) {
    Previous next;
    next.world_from_cam = *world_from_cam;
    const Eigen::Isometry3f to_world = world_from_cam->cast<float>();
    for (const Eigen::Vector3f& c : out.nodes.centroid) next.centroid_world.push_back(to_world * c);
    next.lab_mean = out.nodes.lab_mean;
    next.marginals = out.marginals;
    previous_ = std::move(next);
  } else {
    previous_.reset();
  }
  return out;
}

FrameLabelling RecursiveLabeller::SingleFrame(const FrameLabelling& labelling) const {
  FrameLabelling out;
  out.superpixels = labelling.superpixels;
  out.nodes = labelling.nodes;
  out.unary_posterior = labelling.unary_posterior;
  out.ms = labelling.ms;
  Infer(out, nullptr, nullptr);
  return out;
}

void RecursiveLabeller::Infer(FrameLabelling& out, const Previous* previous,
                              const Pose* world_from_cam) const {
  const int L = model_.num_labels;
  const int n = out.nodes.size();
  auto start = Clock::now();
  std::vector<Eigen::Vector3f> points = out.nodes.centroid;
  std::vector<Eigen::Vector3f> colours = out.nodes.lab_mean;
  int m = 0;
  if (previous != nullptr) {
    const Eigen::Isometry3f cam_from_world = world_from_cam->inverse().cast<float>();
    for (const Eigen::Vector3f& c : previous->centroid_world) points.push_back(cam_from_world * c);
    colours.insert(colours.end(), previous->lab_mean.begin(), previous->lab_mean.end());
    m = static_cast<int>(previous->centroid_world.size());
  }
  const std::vector<TreeEdge> tree = EuclideanMst(points);
  out.ms.mst = MsSince(start);

  start = Clock::now();
  crf::Energy energy(n + m, L);
  for (int i = 0; i < n; ++i) {
    for (int l = 0; l < L; ++l) {
      energy.unary(i)[l] = Cost(out.unary_posterior[static_cast<std::size_t>(i) * L + l]);
    }
  }
  for (int i = 0; i < m; ++i) {
    for (int l = 0; l < L; ++l) {
      energy.unary(n + i)[l] = Cost(std::max(
          options_.evidence_floor, previous->marginals[static_cast<std::size_t>(i) * L + l]));
    }
  }
  energy.ReserveEdges(tree.size());
  std::vector<bool> evidence_used(m, false);
  for (const TreeEdge& e : tree) {
    // Edges between two old nodes are unused: the old frame is evidence, not inferred again.
    if (e.i >= n && e.j >= n) continue;
    if (e.i >= n) evidence_used[e.i - n] = true;
    if (e.j >= n) evidence_used[e.j - n] = true;
    energy.AddPottsEdge(e.i, e.j,
                        model_.pairwise.Weight((colours[e.i] - colours[e.j]).norm(), e.length));
  }
  out.evidence_nodes =
      static_cast<int>(std::count(evidence_used.begin(), evidence_used.end(), true));
  out.used_previous = previous != nullptr;
  const crf::TreeBpResult marginals = crf::TreeMarginals(energy);
  const crf::TreeBpResult map = crf::TreeMap(energy);
  out.marginals.assign(marginals.marginals.begin(),
                       marginals.marginals.begin() + static_cast<std::ptrdiff_t>(n) * L);
  out.labels.resize(n);
  for (int i = 0; i < n; ++i) out.labels[i] = static_cast<std::uint8_t>(map.labels[i]);
  out.ms.bp = MsSince(start);
}

}  // namespace semap
