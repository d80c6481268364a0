#include "semantic3d/mesh_labelling.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <utility>

#include "core/error.h"

namespace semap {
namespace {

// Unique undirected mesh edges (i < j).
std::vector<std::pair<int, int>> MeshEdges(const TriangleMesh& mesh) {
  std::vector<std::pair<int, int>> edges;
  edges.reserve(mesh.faces.size() * 3);
  for (const Eigen::Vector3i& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      const int a = f[k], b = f[(k + 1) % 3];
      if (a != b) edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  return edges;
}

// The label with most votes among `counts`, or -1 when all are zero.
template <typename Count>
int Argmax(const Count* counts, int n) {
  int best = -1;
  Count best_count = 0;
  for (int l = 0; l < n; ++l) {
    if (counts[l] > best_count) {
      best_count = counts[l];
      best = l;
    }
  }
  return best;
}

// Share of face f's votes that went to `label`.
float VoteShare(const MeshLabelAccumulator& acc, size_t f, int label) {
  uint64_t total = 0;
  for (int l = 0; l < acc.num_labels(); ++l) total += acc.votes(f, l);
  if (total == 0 || label >= acc.num_labels()) return 0.0F;
  return static_cast<float>(acc.votes(f, label)) / static_cast<float>(total);
}

}  // namespace

MeshLabelMethod ParseMeshLabelMethod(const std::string& name) {
  return MeshLabellingOptions::kMethodNames.Parse(name, "mesh labelling: unknown method");
}

ScoreFusion ParseScoreFusion(const std::string& name) {
  return MeshLabellingOptions::kFusionNames.Parse(name, "mesh labelling: unknown score fusion");
}

std::string ToString(MeshLabelMethod method) {
  return MeshLabellingOptions::kMethodNames.Name(method);
}

std::string ToString(ScoreFusion fusion) { return MeshLabellingOptions::kFusionNames.Name(fusion); }

void MeshLabellingOptions::Check() const {
  if (!(max_depth_m > 0)) throw Error("mesh labelling options: maximum depth must be > 0 m");
  if (!(potts_weight >= 0) || !std::isfinite(potts_weight)) {
    throw Error("mesh labelling options: Potts weight must be finite and >= 0");
  }
  if (!(potts_sigma_m > 0)) throw Error("mesh labelling options: Potts sigma must be > 0 m");
  if (!(min_probability > 0 && min_probability < 1)) {
    throw Error("mesh labelling options: minimum probability must be in (0, 1)");
  }
  expansion.Check();
}

MeshLabelAccumulator::MeshLabelAccumulator(const TriangleMesh& mesh, int num_labels)
    : mesh_(mesh), num_labels_(num_labels) {
  SEMAP_CHECK(num_labels > 0 && num_labels < 255) << num_labels;
  const size_t v = mesh.vertices.size() * num_labels;
  votes_.assign(mesh.faces.size() * num_labels, 0);
  observations_.assign(mesh.vertices.size(), 0);
  max_.assign(v, 0.0F);
  sum_.assign(v, 0.0F);
  weighted_sum_.assign(v, 0.0F);
  weight_.assign(mesh.vertices.size(), 0.0F);
}

void MeshLabelAccumulator::AddFrame(const FaceBuffer& buffer, const cv::Mat& labels,
                                    const ClassScores* scores, const PinholeCamera& camera,
                                    const std::string& source) {
  SEMAP_CHECK(!buffer.corner.empty()) << "face buffer rendered without corners";
  if (labels.type() != CV_8UC1 || labels.size() != buffer.face.size()) {
    throw Error(source, "label image is not 8-bit single-channel of the camera's size " +
                            std::to_string(buffer.face.cols) + "x" +
                            std::to_string(buffer.face.rows));
  }
  if (scores != nullptr && (scores->width != labels.cols || scores->height != labels.rows ||
                            scores->num_labels != num_labels_)) {
    throw Error(source, "class scores of " + std::to_string(scores->width) + "x" +
                            std::to_string(scores->height) + "x" +
                            std::to_string(scores->num_labels) + " do not match the " +
                            std::to_string(labels.cols) + "x" + std::to_string(labels.rows) +
                            " image and " + std::to_string(num_labels_) + " labels");
  }
  std::vector<float> one_hot(num_labels_);
  for (int y = 0; y < labels.rows; ++y) {
    const int* face_row = buffer.face.ptr<int>(y);
    const float* depth_row = buffer.depth.ptr<float>(y);
    const uint8_t* corner_row = buffer.corner.ptr<uint8_t>(y);
    const uint8_t* label_row = labels.ptr<uint8_t>(y);
    const double ry = (y - camera.cy) / camera.fy;
    for (int x = 0; x < labels.cols; ++x) {
      const int f = face_row[x];
      if (f < 0) continue;
      const int label = label_row[x];
      std::span<const float> p;
      if (scores != nullptr) {
        p = scores->pixel(x, y);
      } else {
        if (label >= num_labels_) continue;
        std::fill(one_hot.begin(), one_hot.end(), 0.0F);
        one_hot[label] = 1.0F;
        p = one_hot;
      }
      if (label < num_labels_) ++votes_[static_cast<size_t>(f) * num_labels_ + label];
      const int v = mesh_.faces[f][corner_row[x]];
      const double rx = (x - camera.cx) / camera.fx;
      const float w = static_cast<float>(1.0 / (depth_row[x] * std::sqrt(rx * rx + ry * ry + 1)));
      ++observations_[v];
      weight_[v] += w;
      float* mx = &max_[static_cast<size_t>(v) * num_labels_];
      float* sm = &sum_[static_cast<size_t>(v) * num_labels_];
      float* ws = &weighted_sum_[static_cast<size_t>(v) * num_labels_];
      for (int l = 0; l < num_labels_; ++l) {
        mx[l] = std::max(mx[l], p[l]);
        sm[l] += p[l];
        ws[l] += w * p[l];
      }
      ++registered_pixels_;
    }
  }
}

void MeshLabelAccumulator::Merge(const MeshLabelAccumulator& other) {
  SEMAP_CHECK(other.votes_.size() == votes_.size() && other.max_.size() == max_.size());
  for (size_t i = 0; i < votes_.size(); ++i) votes_[i] += other.votes_[i];
  for (size_t i = 0; i < observations_.size(); ++i) {
    observations_[i] += other.observations_[i];
    weight_[i] += other.weight_[i];
  }
  for (size_t i = 0; i < max_.size(); ++i) {
    max_[i] = std::max(max_[i], other.max_[i]);
    sum_[i] += other.sum_[i];
    weighted_sum_[i] += other.weighted_sum_[i];
  }
  registered_pixels_ += other.registered_pixels_;
}

float MeshLabelAccumulator::FusedScore(size_t v, int l, ScoreFusion fusion) const {
  if (observations_[v] == 0) return 0.0F;
  const size_t i = v * num_labels_ + l;
  switch (fusion) {
    case ScoreFusion::kMax:
      return max_[i];
    case ScoreFusion::kAverage:
      return sum_[i] / static_cast<float>(observations_[v]);
    case ScoreFusion::kWeighted:
      return weighted_sum_[i] / weight_[v];
  }
  return 0.0F;
}

size_t MeshLabelAccumulator::bytes() const {
  return votes_.size() * sizeof(uint32_t) + observations_.size() * sizeof(uint32_t) +
         (max_.size() + sum_.size() + weighted_sum_.size() + weight_.size()) * sizeof(float);
}

MeshLabelling LabelByVote(const TriangleMesh& mesh, const MeshLabelAccumulator& acc,
                          uint8_t void_id) {
  const int n = acc.num_labels();
  MeshLabelling out;
  out.face_labels.assign(mesh.faces.size(), void_id);
  out.face_confidence.assign(mesh.faces.size(), 0.0F);
  std::vector<uint32_t> vertex_votes(mesh.vertices.size() * n, 0);
  std::vector<uint32_t> counts(n);
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    for (int l = 0; l < n; ++l) counts[l] = acc.votes(f, l);
    const int best = Argmax(counts.data(), n);
    if (best < 0) {
      ++out.unseen_faces;
      continue;
    }
    out.face_labels[f] = static_cast<uint8_t>(best);
    out.face_confidence[f] = VoteShare(acc, f, best);
    for (int k = 0; k < 3; ++k) {
      uint32_t* vv = &vertex_votes[static_cast<size_t>(mesh.faces[f][k]) * n];
      for (int l = 0; l < n; ++l) vv[l] += counts[l];
    }
  }
  out.vertex_labels.assign(mesh.vertices.size(), void_id);
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    const int best = Argmax(&vertex_votes[v * n], n);
    if (best >= 0) out.vertex_labels[v] = static_cast<uint8_t>(best);
  }
  return out;
}

crf::Energy BuildMeshEnergy(const TriangleMesh& mesh, const MeshLabelAccumulator& acc,
                            const MeshLabellingOptions& options) {
  options.Check();
  const int n = acc.num_labels();
  crf::Energy energy(static_cast<int>(mesh.vertices.size()), n);
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    std::span<float> u = energy.unary(static_cast<int>(v));
    if (acc.observations(v) == 0) continue;  // zero unaries: the neighbours decide
    for (int l = 0; l < n; ++l) {
      u[l] = -std::log(std::max(acc.FusedScore(v, l, options.fusion), options.min_probability));
    }
  }
  const std::vector<std::pair<int, int>> edges = MeshEdges(mesh);
  energy.ReserveEdges(edges.size());
  const float inv_two_sigma2 = 1.0F / (2.0F * options.potts_sigma_m * options.potts_sigma_m);
  for (const auto& [i, j] : edges) {
    const float d2 = (mesh.vertices[i] - mesh.vertices[j]).squaredNorm();
    energy.AddPottsEdge(i, j, options.potts_weight * std::exp(-d2 * inv_two_sigma2));
  }
  return energy;
}

MeshLabelling LabelByCrf(const TriangleMesh& mesh, const MeshLabelAccumulator& acc,
                         const MeshLabellingOptions& options, uint8_t void_id, Progress& progress) {
  const auto start = std::chrono::steady_clock::now();
  const crf::Energy energy = BuildMeshEnergy(mesh, acc, options);
  const double build_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::vector<crf::Label> labels;
  const crf::ExpansionSummary summary =
      crf::AlphaExpansion(energy, labels, options.expansion, progress);

  // Vertices of components without any registered pixel carry no evidence: void.
  const size_t num_vertices = mesh.vertices.size();
  std::vector<std::vector<int>> neighbours(num_vertices);
  for (const crf::PottsEdge& e : energy.edges()) {
    neighbours[e.i].push_back(static_cast<int>(e.j));
    neighbours[e.j].push_back(static_cast<int>(e.i));
  }
  std::vector<uint8_t> reached(num_vertices, 0);
  std::deque<int> queue;
  for (size_t v = 0; v < num_vertices; ++v) {
    if (acc.observations(v) > 0) {
      reached[v] = 1;
      queue.push_back(static_cast<int>(v));
    }
  }
  while (!queue.empty()) {
    const int v = queue.front();
    queue.pop_front();
    for (const int w : neighbours[v]) {
      if (!reached[w]) {
        reached[w] = 1;
        queue.push_back(w);
      }
    }
  }
  MeshLabelling out;
  out.vertex_labels.resize(num_vertices);
  for (size_t v = 0; v < num_vertices; ++v) {
    out.vertex_labels[v] = reached[v] ? static_cast<uint8_t>(labels[v]) : void_id;
  }
  out.face_labels.resize(mesh.faces.size());
  out.face_confidence.resize(mesh.faces.size());
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const Eigen::Vector3i& face = mesh.faces[f];
    const uint8_t a = out.vertex_labels[face[0]], b = out.vertex_labels[face[1]],
                  c = out.vertex_labels[face[2]];
    uint8_t label = a;
    if (b == c) {
      label = b;
    } else if (a != b && a != c) {
      int best = 0;
      for (int k = 1; k < 3; ++k) {
        if (acc.observations(face[k]) > acc.observations(face[best])) best = k;
      }
      label = out.vertex_labels[face[best]];
    }
    out.face_labels[f] = label;
    out.face_confidence[f] = VoteShare(acc, f, label);
    if (label == void_id) ++out.unseen_faces;
  }
  const auto parts = energy.EvaluateParts(labels);
  out.crf = {{"initial_energy", summary.initial_energy},
             {"final_energy", summary.final_energy},
             {"unary", parts.unary},
             {"pairwise", parts.pairwise},
             {"sweeps", summary.sweeps},
             {"nodes", energy.num_nodes()},
             {"edges", energy.edges().size()},
             {"build_s", build_s},
             {"inference_s", summary.seconds}};
  return out;
}

MeshLabelling LabelMesh(const TriangleMesh& mesh, const MeshLabelAccumulator& acc,
                        const MeshLabellingOptions& options, uint8_t void_id, Progress& progress) {
  if (options.method == MeshLabelMethod::kVote) return LabelByVote(mesh, acc, void_id);
  return LabelByCrf(mesh, acc, options, void_id, progress);
}

cv::Mat ProjectFaceLabels(const TriangleMesh& mesh, const std::vector<uint8_t>& face_labels,
                          const PinholeCamera& camera, const Pose& cam_from_world,
                          const FaceBufferOptions& options, uint8_t void_id) {
  SEMAP_CHECK(face_labels.size() == mesh.faces.size()) << "one label per face expected";
  FaceBufferOptions no_corners = options;
  no_corners.corners = false;
  const FaceBuffer buffer = RenderFaceBuffer(mesh, camera, cam_from_world, no_corners);
  cv::Mat out(camera.height, camera.width, CV_8UC1, cv::Scalar(void_id));
  for (int y = 0; y < out.rows; ++y) {
    const int* face_row = buffer.face.ptr<int>(y);
    uint8_t* out_row = out.ptr<uint8_t>(y);
    for (int x = 0; x < out.cols; ++x) {
      if (face_row[x] >= 0) out_row[x] = face_labels[face_row[x]];
    }
  }
  return out;
}

}  // namespace semap
