#include "semantic3d/semantic3d_sequence.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <set>
#include <unordered_map>

#include "core/error.h"
#include "core/parallel.h"
#include "eval/mesh_metrics.h"
#include "io/atomic_file.h"
#include "io/image_io.h"
#include "io/label_image.h"
#include "io/ply.h"
#include "io/project.h"
#include "semantic3d/labelled_mesh_io.h"

namespace semap {
namespace fs = std::filesystem;
namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::vector<int> SelectFrames(const Dataset& dataset, const Semantic3dOptions& options,
                              int stride) {
  const int end =
      options.end_frame < 0 ? dataset.size() : std::min(options.end_frame, dataset.size());
  const std::set<int> skip(options.skip.begin(), options.skip.end());
  std::vector<int> frames;
  for (int i = options.first_frame; i < end; i += stride) {
    if (!skip.count(i)) frames.push_back(i);
  }
  return frames;
}

nlohmann::json Scores(const ConfusionMatrix& m) {
  const LabelMetricsSummary s = m.Summary();
  auto pct = [](double v) { return std::round(v * 1000) / 10; };
  nlohmann::json per_class = nlohmann::json::object();
  for (const ClassLabelMetrics& c : m.PerClass()) {
    if (c.gt_pixels == 0 && c.predicted_pixels == 0) continue;
    per_class[c.name] = {{"recall_pct", c.recall ? nlohmann::json(pct(*c.recall)) : nullptr},
                         {"iou_pct", c.iou ? nlohmann::json(pct(*c.iou)) : nullptr}};
  }
  return {{"global_pct", pct(s.global_accuracy)},
          {"class_average_recall_pct", pct(s.class_average_recall)},
          {"mean_iou_pct", pct(s.mean_iou)},
          {"pixels", s.pixels},
          {"per_class", per_class}};
}

}  // namespace

Pose LeftCamFromWorld(const Dataset& dataset, const Pose& world_from_ref) {
  return (world_from_ref * dataset.rig().reference_from_left).inverse();
}

MeshLabelAccumulator AccumulateFrames(const Dataset& dataset,
                                      const std::vector<Pose>& world_from_ref,
                                      const TriangleMesh& mesh, const FrameLabelSource& source,
                                      const std::vector<int>& frames, double max_depth_m,
                                      const LabelSet& labels, Progress& progress) {
  const PinholeCamera& camera = dataset.rig().left;
  FaceBufferOptions buffer_options;
  buffer_options.max_depth_m = max_depth_m;
  buffer_options.corners = true;
  std::vector<std::unique_ptr<MeshLabelAccumulator>> per_thread(MaxParallelThreads());
  ParallelFrames(frames, progress, [&](int frame, int thread) {
    if (!per_thread[thread]) {
      per_thread[thread] = std::make_unique<MeshLabelAccumulator>(mesh, labels.num_classes());
    }
    const FrameLabels frame_labels = LoadFrameLabels(dataset, source, frame, labels);
    const FaceBuffer buffer = RenderFaceBuffer(
        mesh, camera, LeftCamFromWorld(dataset, world_from_ref[frame]), buffer_options);
    per_thread[thread]->AddFrame(buffer, frame_labels.labels,
                                 frame_labels.scores ? &*frame_labels.scores : nullptr, camera,
                                 frame_labels.source);
  });
  MeshLabelAccumulator total(mesh, labels.num_classes());
  for (const auto& acc : per_thread) {
    if (acc) total.Merge(*acc);
  }
  return total;
}

LabelEvaluation EvaluateReprojection(const Dataset& dataset,
                                     const std::vector<Pose>& world_from_ref,
                                     const TriangleMesh& mesh,
                                     const std::vector<std::vector<uint8_t>>& face_labellings,
                                     const FrameLabelSource& source, const std::vector<int>& frames,
                                     double max_depth_m, const LabelSet& labels,
                                     Progress& progress) {
  if (!dataset.has_gt_labels()) throw Error(dataset.root(), "has no ground-truth labels");
  const PinholeCamera& camera = dataset.rig().left;
  FaceBufferOptions buffer_options;
  buffer_options.max_depth_m = max_depth_m;
  const uint8_t void_id = labels.has_void() ? labels.void_id() : 255;
  struct Partial {
    std::unique_ptr<ConfusionMatrix> image;
    std::vector<ConfusionMatrix> meshes;
    int64_t gt_pixels = 0, covered = 0;
  };
  std::vector<Partial> per_thread(MaxParallelThreads());
  ParallelFrames(frames, progress, [&](int frame, int thread) {
    Partial& part = per_thread[thread];
    if (!part.image) {
      part.image = std::make_unique<ConfusionMatrix>(labels);
      part.meshes.assign(face_labellings.size(), ConfusionMatrix(labels));
    }
    const cv::Mat gt = dataset.LoadFrame(frame, {false, false, true}).gt_labels;
    const FrameLabels predicted = LoadFrameLabels(dataset, source, frame, labels);
    const FaceBuffer buffer = RenderFaceBuffer(
        mesh, camera, LeftCamFromWorld(dataset, world_from_ref[frame]), buffer_options);
    // Ground truth restricted to the pixels the mesh covers.
    cv::Mat covered_gt = gt.clone();
    for (int y = 0; y < gt.rows; ++y) {
      const int* face_row = buffer.face.ptr<int>(y);
      uint8_t* gt_row = covered_gt.ptr<uint8_t>(y);
      for (int x = 0; x < gt.cols; ++x) {
        if (gt_row[x] == void_id) continue;
        ++part.gt_pixels;
        if (face_row[x] < 0) {
          gt_row[x] = void_id;
        } else {
          ++part.covered;
        }
      }
    }
    const std::string name = std::to_string(frame);
    part.image->Add(covered_gt, predicted.labels, name);
    for (size_t m = 0; m < face_labellings.size(); ++m) {
      cv::Mat projected(gt.size(), CV_8UC1, cv::Scalar(void_id));
      for (int y = 0; y < gt.rows; ++y) {
        const int* face_row = buffer.face.ptr<int>(y);
        uint8_t* out_row = projected.ptr<uint8_t>(y);
        for (int x = 0; x < gt.cols; ++x) {
          if (face_row[x] >= 0) out_row[x] = face_labellings[m][face_row[x]];
        }
      }
      part.meshes[m].Add(covered_gt, projected, name);
    }
  });
  LabelEvaluation out{
      ConfusionMatrix(labels),
      std::vector<ConfusionMatrix>(face_labellings.size(), ConfusionMatrix(labels))};
  for (const Partial& part : per_thread) {
    if (!part.image) continue;
    out.image.Merge(*part.image);
    for (size_t m = 0; m < part.meshes.size(); ++m) out.meshes[m].Merge(part.meshes[m]);
    out.gt_pixels += part.gt_pixels;
    out.covered_pixels += part.covered;
  }
  return out;
}

GeometricLabelAccuracy EvaluateFaceLabels(const TriangleMesh& mesh,
                                          const std::vector<uint8_t>& face_labels,
                                          const TriangleMesh& reference, double threshold_m,
                                          const LabelSet& labels) {
  SEMAP_CHECK(face_labels.size() == mesh.faces.size()) << "one label per face expected";
  if (reference.face_labels.size() != reference.faces.size()) {
    throw Error("reference mesh for geometric label accuracy has no face labels");
  }
  GeometricLabelAccuracy out{ConfusionMatrix(labels)};
  out.faces = static_cast<int64_t>(mesh.faces.size());
  if (mesh.faces.empty()) return out;
  Eigen::AlignedBox3f region;
  for (const Eigen::Vector3f& v : mesh.vertices) region.extend(v);
  region.min().array() -= static_cast<float>(threshold_m);
  region.max().array() += static_cast<float>(threshold_m);
  // Cells of at least the threshold, so that every face within the threshold of a point
  // overlaps one of the 27 cells around it; at least 1 m so that large world faces (walls,
  // ground cells) enter few cells.
  const double cell = std::max(threshold_m, 1.0);
  auto index = [&](double c, float lo) { return static_cast<int64_t>((c - lo) / cell); };
  auto key = [](int64_t x, int64_t y, int64_t z) {
    return static_cast<uint64_t>(x) << 42 | static_cast<uint64_t>(y) << 21 |
           static_cast<uint64_t>(z);
  };
  std::unordered_map<uint64_t, std::vector<uint32_t>> cells;
  for (size_t f = 0; f < reference.faces.size(); ++f) {
    Eigen::AlignedBox3f box;
    for (int k = 0; k < 3; ++k) box.extend(reference.vertices[reference.faces[f][k]]);
    if (!box.intersects(region)) continue;
    box = box.intersection(region);
    for (int64_t x = index(box.min().x(), region.min().x());
         x <= index(box.max().x(), region.min().x()); ++x) {
      for (int64_t y = index(box.min().y(), region.min().y());
           y <= index(box.max().y(), region.min().y()); ++y) {
        for (int64_t z = index(box.min().z(), region.min().z());
             z <= index(box.max().z(), region.min().z()); ++z) {
          cells[key(x, y, z)].push_back(static_cast<uint32_t>(f));
        }
      }
    }
  }
  std::vector<uint8_t> truth(mesh.faces.size(), labels.has_void() ? labels.void_id() : 255);
  std::vector<uint8_t> matched(mesh.faces.size(), 0);
#pragma omp parallel for schedule(dynamic, 4096)
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const Eigen::Vector3i& face = mesh.faces[f];
    const Eigen::Vector3d c =
        ((mesh.vertices[face[0]] + mesh.vertices[face[1]] + mesh.vertices[face[2]]) / 3.0F)
            .cast<double>();
    const int64_t cx = index(c.x(), region.min().x()), cy = index(c.y(), region.min().y()),
                  cz = index(c.z(), region.min().z());
    double best = threshold_m;
    int best_face = -1;
    for (int64_t x = std::max<int64_t>(cx - 1, 0); x <= cx + 1; ++x) {
      for (int64_t y = std::max<int64_t>(cy - 1, 0); y <= cy + 1; ++y) {
        for (int64_t z = std::max<int64_t>(cz - 1, 0); z <= cz + 1; ++z) {
          const auto it = cells.find(key(x, y, z));
          if (it == cells.end()) continue;
          for (const uint32_t r : it->second) {
            const Eigen::Vector3i& rf = reference.faces[r];
            const double d = PointTriangleDistance(c, reference.vertices[rf[0]].cast<double>(),
                                                   reference.vertices[rf[1]].cast<double>(),
                                                   reference.vertices[rf[2]].cast<double>());
            if (d <= best) {
              best = d;
              best_face = static_cast<int>(r);
            }
          }
        }
      }
    }
    if (best_face >= 0) {
      truth[f] = reference.face_labels[best_face];
      matched[f] = 1;
    }
  }
  for (const uint8_t m : matched) out.matched_faces += m;
  out.right.assign(mesh.faces.size(), 255);
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    // Scored as the confusion matrix scores: not where the world's own label is void.
    if (matched[f] && labels.IsClass(truth[f])) out.right[f] = face_labels[f] == truth[f] ? 1 : 0;
  }
  const cv::Mat gt(1, static_cast<int>(truth.size()), CV_8UC1, truth.data());
  const cv::Mat pred(1, static_cast<int>(face_labels.size()), CV_8UC1,
                     const_cast<uint8_t*>(face_labels.data()));
  out.confusion.Add(gt, pred, "faces");
  return out;
}

void Semantic3dOptions::Check() const {
  labelling.Check();
  if (frame_stride < 1) throw Error("semantic3d options: frame stride must be >= 1");
  if (eval_stride < 1) throw Error("semantic3d options: evaluation stride must be >= 1");
  if (first_frame < 0) throw Error("semantic3d options: first frame must be >= 0");
  if (!(geometric_threshold_m > 0)) {
    throw Error("semantic3d options: geometric threshold must be > 0 m");
  }
}

nlohmann::json Semantic3dSummary::ToJson() const {
  return {{"frames", frames},
          {"faces", faces},
          {"vertices", vertices},
          {"registered_pixels", registered_pixels},
          {"unseen_faces", unseen_faces},
          {"accumulate_s", accumulate_s},
          {"label_s", label_s},
          {"crf", crf},
          {"evaluation", evaluation},
          {"outputs", outputs}};
}

LabelSet ResolveLabelSet(const Dataset& dataset, const std::string& name) {
  if (!name.empty()) return LabelSet::Load(name);
  if (dataset.gt_label_set()) return LabelSet::Load(*dataset.gt_label_set());
  throw Error(dataset.root(), "has no ground-truth label set; name the label set (--labelset)");
}

Semantic3dSummary LabelMeshSequence(const Dataset& dataset, const std::vector<Pose>& world_from_ref,
                                    const fs::path& mesh_path, const FrameLabelSource& source,
                                    const Semantic3dOptions& options, const fs::path& out_dir,
                                    Progress& progress) {
  options.Check();
  if (static_cast<int>(world_from_ref.size()) != dataset.size()) {
    throw Error(dataset.root(), std::to_string(world_from_ref.size()) + " poses for " +
                                    std::to_string(dataset.size()) + " frames");
  }
  const LabelSet labels = ResolveLabelSet(dataset, options.label_set);
  const uint8_t void_id = labels.has_void() ? labels.void_id() : 255;
  EnsureWritableDir(out_dir);
  const TriangleMesh mesh = ReadPlyMesh(mesh_path);
  if (mesh.faces.empty()) throw Error(mesh_path, "mesh has no faces to label");
  const std::vector<int> frames =
      source.Available(SelectFrames(dataset, options, options.frame_stride));
  if (frames.empty())
    throw Error(dataset.root(), "no frames selected (with labels) to label the mesh");

  Semantic3dSummary summary;
  summary.frames = static_cast<int>(frames.size());
  summary.faces = mesh.faces.size();
  summary.vertices = mesh.vertices.size();
  auto start = std::chrono::steady_clock::now();
  progress.BeginStage("semantic3d", static_cast<int64_t>(frames.size()));
  const MeshLabelAccumulator acc =
      AccumulateFrames(dataset, world_from_ref, mesh, source, frames, options.labelling.max_depth_m,
                       labels, progress);
  progress.EndStage();
  summary.accumulate_s = SecondsSince(start);
  summary.registered_pixels = acc.registered_pixels();
  start = std::chrono::steady_clock::now();
  const MeshLabelling labelling = LabelMesh(mesh, acc, options.labelling, void_id, progress);
  summary.label_s = SecondsSince(start);
  summary.unseen_faces = labelling.unseen_faces;
  summary.crf = labelling.crf;
  WriteLabelledMesh(out_dir / project_files::kLabelledMesh, mesh, labelling.face_labels,
                    labelling.vertex_labels, labelling.face_confidence, labels);
  summary.outputs.push_back(project_files::kLabelledMesh);

  if (options.evaluate && dataset.has_gt_labels() && dataset.gt_label_set() == labels.name()) {
    const std::vector<int> eval_frames =
        source.Available(SelectFrames(dataset, options, options.eval_stride));
    progress.BeginStage("semantic3d-eval", static_cast<int64_t>(eval_frames.size()));
    const LabelEvaluation e =
        EvaluateReprojection(dataset, world_from_ref, mesh, {labelling.face_labels}, source,
                             eval_frames, options.labelling.max_depth_m, labels, progress);
    progress.EndStage();
    summary.evaluation["frames"] = eval_frames.size();
    summary.evaluation["coverage_pct"] =
        e.gt_pixels > 0 ? std::round(1000.0 * e.covered_pixels / e.gt_pixels) / 10 : 0.0;
    summary.evaluation["image_labels"] = Scores(e.image);
    summary.evaluation["reprojected_mesh"] = Scores(e.meshes[0]);
    if (dataset.world_mesh() && fs::exists(*dataset.world_mesh())) {
      const TriangleMesh world = ReadPlyMesh(*dataset.world_mesh());
      const GeometricLabelAccuracy g = EvaluateFaceLabels(mesh, labelling.face_labels, world,
                                                          options.geometric_threshold_m, labels);
      nlohmann::json geometric = Scores(g.confusion);
      geometric["matched_faces"] = g.matched_faces;
      geometric["threshold_m"] = options.geometric_threshold_m;
      // By the faces' horizontal distance to the nearest camera of the labelled frames.
      std::vector<Eigen::Vector3d> path;
      for (int frame : frames)
        path.push_back(LeftCamFromWorld(dataset, world_from_ref[frame]).inverse().translation());
      std::vector<Eigen::Vector3f> centroids(mesh.faces.size());
      for (size_t f = 0; f < mesh.faces.size(); ++f) {
        const Eigen::Vector3i& face = mesh.faces[f];
        centroids[f] =
            (mesh.vertices[face[0]] + mesh.vertices[face[1]] + mesh.vertices[face[2]]) / 3.0F;
      }
      geometric["bands"] =
          ShareByBand(DistanceToPath(centroids, path, kMeshBandEdgesM.back()), g.right);
      summary.evaluation["faces_vs_world"] = geometric;
    }
  }
  return summary;
}

}  // namespace semap
