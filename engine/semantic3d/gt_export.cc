#include "semantic3d/gt_export.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <numeric>
#include <opencv2/core.hpp>
#include <tuple>
#include <unordered_map>

#include "core/error.h"
#include "core/parallel.h"
#include "io/atomic_file.h"
#include "io/image_io.h"
#include "io/label_image.h"
#include "io/pfm.h"
#include "semantic3d/face_buffer.h"
#include "semantic3d/hole_fill.h"
#include "semantic3d/semantic3d_sequence.h"

namespace semap {
namespace fs = std::filesystem;
namespace {

int Find(std::vector<int>& parent, int v) {
  while (parent[v] != v) v = parent[v] = parent[parent[v]];
  return v;
}

// The closed boundary loops of a mesh (each a cycle of vertex indices, following the faces'
// orientation), with the connected component of each.
struct BoundaryLoop {
  std::vector<int> vertices;
  int component = 0;
  double length = 0;
};

std::vector<BoundaryLoop> BoundaryLoops(const TriangleMesh& mesh) {
  const auto n = static_cast<int>(mesh.num_vertices());
  std::unordered_map<std::uint64_t, int> uses;  // undirected edge -> faces using it
  uses.reserve(mesh.num_faces() * 3);
  const auto key = [](int a, int b) {
    return (static_cast<std::uint64_t>(std::min(a, b)) << 32) |
           static_cast<std::uint32_t>(std::max(a, b));
  };
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  for (const Eigen::Vector3i& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      ++uses[key(f[k], f[(k + 1) % 3])];
      const int a = Find(parent, f[k]), b = Find(parent, f[(k + 1) % 3]);
      if (a != b) parent[a] = b;
    }
  }
  // Boundary edges, directed as in their face: out[v] lists the w of every edge v -> w.
  std::unordered_multimap<int, int> out;
  for (const Eigen::Vector3i& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      const int a = f[k], b = f[(k + 1) % 3];
      if (uses[key(a, b)] == 1) out.emplace(a, b);
    }
  }
  std::vector<BoundaryLoop> loops;
  while (!out.empty()) {
    const auto first = out.begin();
    const int start = first->first;
    BoundaryLoop loop;
    loop.vertices.push_back(start);
    int at = first->second;
    out.erase(first);
    while (at != start) {
      const auto next = out.find(at);
      if (next == out.end()) break;  // an open chain (a non-manifold fan): not a loop
      loop.vertices.push_back(at);
      at = next->second;
      out.erase(next);
    }
    if (at != start || loop.vertices.size() < 3) continue;
    for (size_t k = 0; k < loop.vertices.size(); ++k) {
      loop.length += (mesh.vertices[loop.vertices[k]] -
                      mesh.vertices[loop.vertices[(k + 1) % loop.vertices.size()]])
                         .norm();
    }
    loop.component = Find(parent, start);
    loops.push_back(std::move(loop));
  }
  return loops;
}

struct InstanceCounts {
  int64_t intersection = 0, truth = 0, exported = 0;
};

// Agreement of the exported frames with the dataset's ground truth, accumulated over frames.
struct Agreement {
  std::mutex mutex;
  int64_t compared = 0, agree = 0, truth_known = 0, truth_covered = 0, at_edges = 0;
  std::map<std::pair<int, int>, int64_t> confusion;  // (truth, exported) of disagreeing pixels
  std::map<int, InstanceCounts> instances;

  // Adds a frame; returns its agreement and coverage.
  std::pair<double, double> Add(const cv::Mat& truth, const cv::Mat& out, uint8_t void_id,
                                const cv::Mat& truth_inst, const cv::Mat& out_inst) {
    int64_t c = 0, a = 0, known = 0, covered = 0, edges = 0;
    std::map<std::pair<int, int>, int64_t> confused;
    std::map<int, InstanceCounts> inst;
    // A pixel is on a label edge when a 4-neighbour's truth differs.
    const auto on_edge = [&](int v, int u) {
      const uint8_t t = truth.at<uint8_t>(v, u);
      return (u > 0 && truth.at<uint8_t>(v, u - 1) != t) ||
             (u + 1 < truth.cols && truth.at<uint8_t>(v, u + 1) != t) ||
             (v > 0 && truth.at<uint8_t>(v - 1, u) != t) ||
             (v + 1 < truth.rows && truth.at<uint8_t>(v + 1, u) != t);
    };
    for (int v = 0; v < truth.rows; ++v) {
      const uint8_t* t = truth.ptr<uint8_t>(v);
      const uint8_t* o = out.ptr<uint8_t>(v);
      for (int u = 0; u < truth.cols; ++u) {
        if (t[u] == void_id) continue;
        ++known;
        if (o[u] == void_id) continue;
        ++covered;
        ++c;
        if (t[u] == o[u]) {
          ++a;
          continue;
        }
        ++confused[{t[u], o[u]}];
        edges += on_edge(v, u);
      }
    }
    if (!truth_inst.empty()) {
      for (int v = 0; v < truth.rows; ++v) {
        const auto* t = truth_inst.ptr<uint16_t>(v);
        const auto* o = out_inst.ptr<uint16_t>(v);
        const uint8_t* o_label = out.ptr<uint8_t>(v);
        for (int u = 0; u < truth.cols; ++u) {
          if (o_label[u] == void_id) continue;  // beyond range or a hole: not compared
          if (t[u] == o[u]) {
            if (t[u] != 0) {
              ++inst[t[u]].intersection;
              ++inst[t[u]].truth;
              ++inst[t[u]].exported;
            }
            continue;
          }
          if (t[u] != 0) ++inst[t[u]].truth;
          if (o[u] != 0) ++inst[o[u]].exported;
        }
      }
    }
    const std::lock_guard lock(mutex);
    compared += c;
    agree += a;
    at_edges += edges;
    for (const auto& [pair, n] : confused) confusion[pair] += n;
    truth_known += known;
    truth_covered += covered;
    for (const auto& [id, n] : inst) {
      InstanceCounts& s = instances[id];
      s.intersection += n.intersection;
      s.truth += n.truth;
      s.exported += n.exported;
    }
    return {c > 0 ? static_cast<double>(a) / c : 1.0,
            known > 0 ? static_cast<double>(covered) / known : 0.0};
  }

  nlohmann::json ToJson(const LabelSet& labels) const {
    nlohmann::json j;
    j["pixels_compared"] = compared;
    j["label_agreement"] = compared > 0 ? static_cast<double>(agree) / compared : 0.0;
    const int64_t wrong = compared - agree;
    j["disagreement_at_label_edges"] = wrong > 0 ? static_cast<double>(at_edges) / wrong : 0.0;
    // The ten largest confusions, truth -> exported, as shares of the disagreeing pixels.
    std::vector<std::pair<int64_t, std::pair<int, int>>> largest;
    for (const auto& [pair, n] : confusion) largest.emplace_back(n, pair);
    std::sort(largest.rbegin(), largest.rend());
    nlohmann::json top = nlohmann::json::array();
    for (size_t k = 0; k < std::min<size_t>(10, largest.size()); ++k) {
      const auto& [n, pair] = largest[k];
      top.push_back({{"truth", labels.at(pair.first).name},
                     {"exported", labels.at(pair.second).name},
                     {"pixels", n},
                     {"share", static_cast<double>(n) / wrong}});
    }
    j["confusions"] = std::move(top);
    j["truth_coverage"] = truth_known > 0 ? static_cast<double>(truth_covered) / truth_known : 0.0;
    if (instances.empty()) return j;
    // Instances large enough to score (100 truth pixels over the frames): their IoU, pooled
    // over the frames.
    double sum = 0, worst = 1;
    int64_t i_all = 0, u_all = 0;
    int scored = 0;
    for (const auto& [id, n] : instances) {
      if (n.truth < 100) continue;
      const int64_t uni = n.truth + n.exported - n.intersection;
      const double iou = static_cast<double>(n.intersection) / uni;
      sum += iou;
      worst = std::min(worst, iou);
      i_all += n.intersection;
      u_all += uni;
      ++scored;
    }
    j["instances_scored"] = scored;
    j["instance_mean_iou"] = scored > 0 ? sum / scored : 0.0;
    j["instance_min_iou"] = scored > 0 ? worst : 0.0;
    j["instance_pooled_iou"] = u_all > 0 ? static_cast<double>(i_all) / u_all : 0.0;
    return j;
  }
};

}  // namespace

fs::path GtExportLayout::File(int folder, int frame, const char* extension) const {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d%s", frame, extension);
  return root_ / kFolders[folder] / name;
}

void GtExportOptions::Check() const {
  if (!(max_depth_m > 0 && std::isfinite(max_depth_m))) {
    throw Error("export-gt: the maximum depth must be > 0");
  }
  if (!(depth_check_m >= 0 && std::isfinite(depth_check_m))) {
    throw Error("export-gt: the depth check tolerance must be >= 0");
  }
  if (hole_max_edges < 0) throw Error("export-gt: the hole size must be >= 0 edges");
}

nlohmann::json GtExportSummary::ToJson() const {
  nlohmann::json j;
  int64_t labelled = 0, no_surface = 0, depth_failed = 0, overridden = 0;
  nlohmann::json per_frame = nlohmann::json::array();
  for (const GtExportFrame& f : frames) {
    labelled += f.labelled;
    no_surface += f.no_surface;
    depth_failed += f.depth_failed;
    overridden += f.overridden;
    per_frame.push_back({{"frame", f.frame},
                         {"labelled", f.labelled},
                         {"no_surface", f.no_surface},
                         {"depth_failed", f.depth_failed},
                         {"overridden", f.overridden},
                         {"agreement", f.agreement},
                         {"coverage", f.coverage}});
  }
  j["frames"] = frames.size();
  j["pixels"] = {{"labelled", labelled},
                 {"no_surface", no_surface},
                 {"depth_failed", depth_failed},
                 {"overridden", overridden}};
  j["holes_covered"] = holes_covered;
  j["hole_faces"] = hole_faces;
  j["seconds"] = seconds;
  if (!evaluation.is_null()) j["evaluation"] = evaluation;
  j["per_frame"] = std::move(per_frame);
  return j;
}

std::vector<Eigen::Vector3i> HolePatches(const TriangleMesh& mesh, int max_edges, int* loops) {
  std::vector<BoundaryLoop> all = BoundaryLoops(mesh);
  // A component's longest loop is its outer border (a quad's only loop, a fused street's rim);
  // its other loops are holes.
  std::unordered_map<int, size_t> longest;
  for (size_t k = 0; k < all.size(); ++k) {
    const auto [it, inserted] = longest.emplace(all[k].component, k);
    if (!inserted && all[k].length > all[it->second].length) it->second = k;
  }
  std::vector<Eigen::Vector3i> patches;
  int covered = 0;
  for (size_t k = 0; k < all.size(); ++k) {
    const BoundaryLoop& loop = all[k];
    if (longest.at(loop.component) == k) continue;
    if (static_cast<int>(loop.vertices.size()) > max_edges) continue;
    const std::vector<Eigen::Vector3i> patch = TriangulatePolyline(mesh, loop.vertices);
    patches.insert(patches.end(), patch.begin(), patch.end());
    ++covered;
  }
  if (loops != nullptr) *loops = covered;
  return patches;
}

GtExportSummary ExportGroundTruth(const Dataset& dataset, const std::vector<Pose>& world_from_ref,
                                  const TriangleMesh& mesh, const std::vector<int>& frames,
                                  const GtExportOptions& options, const LabelSet& labels,
                                  const GtExportInputs& inputs, const fs::path& out_dir,
                                  Progress& progress) {
  const auto start = std::chrono::steady_clock::now();
  options.Check();
  if (static_cast<int>(world_from_ref.size()) != dataset.size()) {
    throw Error(dataset.root(), std::to_string(world_from_ref.size()) + " poses for " +
                                    std::to_string(dataset.size()) + " frames");
  }
  if (mesh.face_labels.size() != mesh.faces.size()) {
    throw Error("export-gt: the mesh has no face labels");
  }
  const bool has_instances = mesh.face_instances.size() == mesh.faces.size();
  if (has_instances) {
    for (const uint32_t id : mesh.face_instances) {
      if (id > 0xffff) {
        throw Error("export-gt: instance id " + std::to_string(id) +
                    " does not fit the 16-bit instance images");
      }
    }
  }
  for (const int f : frames) {
    if (f < 0 || f >= dataset.size()) {
      throw Error(dataset.root(), "frame " + std::to_string(f) + " is not in the dataset");
    }
  }
  const uint8_t void_id = labels.has_void() ? labels.void_id() : 255;

  // The mesh with its holes covered by void faces.
  GtExportSummary summary;
  TriangleMesh covered = mesh;
  if (options.hole_max_edges > 0) {
    const std::vector<Eigen::Vector3i> patches =
        HolePatches(mesh, options.hole_max_edges, &summary.holes_covered);
    summary.hole_faces = static_cast<int64_t>(patches.size());
    covered.faces.insert(covered.faces.end(), patches.begin(), patches.end());
    covered.face_labels.resize(covered.faces.size(), void_id);
    if (has_instances) covered.face_instances.resize(covered.faces.size(), 0);
  }
  const GtExportLayout layout(out_dir);
  for (const char* folder : GtExportLayout::kFolders) EnsureWritableDir(out_dir / folder);
  FaceBufferOptions buffer_options;
  buffer_options.max_depth_m = options.max_depth_m;
  const PinholeCamera& camera = dataset.rig().left;
  const cv::Size size(camera.width, camera.height);
  const auto tol = static_cast<float>(options.depth_check_m);

  Agreement agreement;
  summary.frames.resize(frames.size());
  std::vector<int> order(frames.size());
  std::iota(order.begin(), order.end(), 0);
  progress.BeginStage("export-gt", static_cast<int64_t>(frames.size()));
  ParallelFrames(order, progress, [&](int k, int) {
    const int frame = frames[k];
    const FaceBuffer buffer = RenderFaceBuffer(
        covered, camera, LeftCamFromWorld(dataset, world_from_ref[frame]), buffer_options);
    cv::Mat frame_depth;
    if (tol > 0 && inputs.depth) {
      frame_depth = inputs.depth(frame);
      if (!frame_depth.empty() && (frame_depth.type() != CV_32FC1 || frame_depth.size() != size)) {
        throw Error("export-gt: frame " + std::to_string(frame) + "'s depth map is " +
                    std::to_string(frame_depth.cols) + "x" + std::to_string(frame_depth.rows) +
                    ", not a CV_32FC1 of the camera's " + std::to_string(size.width) + "x" +
                    std::to_string(size.height));
      }
    }
    GtExportFrame& stats = summary.frames[k];
    stats.frame = frame;
    cv::Mat ids(size, CV_8UC1, cv::Scalar(void_id));
    cv::Mat inst(size, CV_16UC1, cv::Scalar(0));
    cv::Mat depth(size, CV_32FC1, cv::Scalar(0));
    for (int v = 0; v < size.height; ++v) {
      const int* face = buffer.face.ptr<int>(v);
      const float* z = buffer.depth.ptr<float>(v);
      const float* zf = frame_depth.empty() ? nullptr : frame_depth.ptr<float>(v);
      auto* id_row = ids.ptr<uint8_t>(v);
      auto* inst_row = inst.ptr<uint16_t>(v);
      auto* depth_row = depth.ptr<float>(v);
      for (int u = 0; u < size.width; ++u) {
        const int f = face[u];
        if (f < 0 || covered.face_labels[f] == void_id) {
          ++stats.no_surface;
          continue;
        }
        if (zf != nullptr && zf[u] > 0 && std::isfinite(zf[u]) && std::abs(z[u] - zf[u]) > tol) {
          ++stats.depth_failed;
          continue;
        }
        id_row[u] = covered.face_labels[f];
        if (has_instances) inst_row[u] = static_cast<uint16_t>(covered.face_instances[f]);
        depth_row[u] = z[u];
      }
    }
    if (inputs.override_labels) {
      if (const std::optional<GtOverride> hand = inputs.override_labels(frame)) {
        if (hand->labels.type() != CV_8UC1 || hand->labels.size() != size ||
            (!hand->instances.empty() &&
             (hand->instances.type() != CV_16UC1 || hand->instances.size() != size))) {
          throw Error("export-gt: frame " + std::to_string(frame) +
                      "'s hand labels do not match the camera's image size");
        }
        for (int v = 0; v < size.height; ++v) {
          const auto* h = hand->labels.ptr<uint8_t>(v);
          const auto* hi = hand->instances.empty() ? nullptr : hand->instances.ptr<uint16_t>(v);
          auto* id_row = ids.ptr<uint8_t>(v);
          auto* inst_row = inst.ptr<uint16_t>(v);
          for (int u = 0; u < size.width; ++u) {
            if (h[u] == void_id) continue;
            id_row[u] = h[u];
            inst_row[u] = hi != nullptr ? hi[u] : 0;
            ++stats.overridden;
          }
        }
      }
    }
    stats.labelled = cv::countNonZero(ids != void_id);
    WriteImage(layout.Labels(frame), ids);
    WriteImage(layout.Instances(frame), inst);
    WritePfm(layout.Depth(frame), depth);
    WriteImage(layout.Color(frame), ColorizeLabels(ids, labels));
    const FramePaths& paths = dataset.frames()[frame];
    if (paths.gt_labels) {
      const cv::Mat truth = ReadImage(*paths.gt_labels, ImageMode::kUnchanged);
      const cv::Mat truth_inst = paths.gt_instances && has_instances
                                     ? ReadImage(*paths.gt_instances, ImageMode::kUnchanged)
                                     : cv::Mat();
      if (truth.type() == CV_8UC1 && truth.size() == size &&
          (truth_inst.empty() || (truth_inst.type() == CV_16UC1 && truth_inst.size() == size))) {
        std::tie(stats.agreement, stats.coverage) =
            agreement.Add(truth, ids, void_id, truth_inst, inst);
      }
    }
  });
  progress.EndStage();
  if (agreement.truth_known > 0) summary.evaluation = agreement.ToJson(labels);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  nlohmann::json j = summary.ToJson();
  j["format"] = "semap-gt-export";
  j["version"] = 1;
  j["label_set"] = labels.name();
  j["options"] = {{"max_depth_m", options.max_depth_m},
                  {"depth_check_m", options.depth_check_m},
                  {"hole_max_edges", options.hole_max_edges}};
  WriteTextFileAtomically(layout.Summary(), j.dump(2) + "\n");
  return summary;
}

}  // namespace semap
