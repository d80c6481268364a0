// The labelled 3D model on a synthetic street (issue #7): accuracy, timing and scale.
//
//   OMP_NUM_THREADS=1 semap_bench_semantic3d accuracy --dataset SYNTH --mesh MESH --out WORK
//                     [--frames 40] [--crf-frames 4] [--strength 1.6] [--noise 1.0]
//     Simulates a classifier from the ground truth (per-class smooth noise fields added to a
//     one-hot logit, softmax: errors come in blobs as a real classifier's do), writes
//     WORK/labels/scores/%06d.npz and the unary labels (argmax) WORK/labels/index/%06d.png,
//     labels --crf-frames frames spread over the sequence with the image CRF
//     (segmentation/image_crf.h) into WORK/image_crf/index/%06d.png, then labels MESH by face
//     vote (of the unary labels) and by the mesh CRF (of the scores) with each fusion. Prints
//     JSON: per-class recall / IoU and global accuracy of the unary labels, the image CRF
//     labels, the vote and the mesh CRF with max / average / weighted fusion, reprojected into
//     the frames and scored on the pixels the mesh covers (all frames; and the image CRF's
//     frames); geometric label accuracy of the faces against the world mesh; and the timing of
//     image CRF inference on every frame (its mean per frame times --frames: frames cost the
//     same, and one frame takes about a minute) against one mesh CRF inference over the same
//     frames, also end to end: segmentation + energy + inference against registration +
//     energy + inference.
//   semap_bench_semantic3d scale --dataset SYNTH --faces 1000000 [--frames 150]
//     The world mesh, its largest faces split into four until it has at least --faces faces,
//     labelled from the ground-truth labels of the first --frames frames by vote and mesh CRF;
//     prints time and peak memory.
// One thread (OMP_NUM_THREADS=1) compares both routes on equal terms.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>

#include "core/error.h"
#include "io/dataset.h"
#include "io/frame_labels.h"
#include "io/image_io.h"
#include "io/ply.h"
#include "segmentation/image_crf.h"
#include "semantic3d/semantic3d_sequence.h"

namespace semap {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double StatusMib(const std::string& field) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(field + ":", 0) == 0) return std::stod(line.substr(field.size() + 1)) / 1024;
  }
  return 0;
}

double Round(double v, double unit) { return std::round(v / unit) * unit; }

ClassScores SimulateScores(const cv::Mat& gt, int num_labels, double strength, double noise,
                           uint64_t seed) {
  cv::theRNG().state = seed;
  std::vector<cv::Mat> fields(num_labels);
  for (int l = 0; l < num_labels; ++l) {
    cv::Mat small(gt.rows / 16 + 2, gt.cols / 16 + 2, CV_32FC1);
    cv::randn(small, 0.0, noise);
    cv::resize(small, fields[l], gt.size(), 0, 0, cv::INTER_LINEAR);
  }
  ClassScores scores(gt.cols, gt.rows, num_labels);
  std::vector<float> logit(num_labels);
  for (int y = 0; y < gt.rows; ++y) {
    for (int x = 0; x < gt.cols; ++x) {
      const int truth = gt.at<uint8_t>(y, x);
      float top = -1e9F;
      for (int l = 0; l < num_labels; ++l) {
        logit[l] = fields[l].at<float>(y, x) + (l == truth ? static_cast<float>(strength) : 0.0F);
        top = std::max(top, logit[l]);
      }
      float sum = 0;
      for (int l = 0; l < num_labels; ++l) sum += logit[l] = std::exp(logit[l] - top);
      std::span<float> p = scores.pixel(x, y);
      for (int l = 0; l < num_labels; ++l) p[l] = logit[l] / sum;
    }
  }
  return scores;
}

nlohmann::json Scores(const ConfusionMatrix& m) {
  const LabelMetricsSummary s = m.Summary();
  nlohmann::json per_class = nlohmann::json::object();
  for (const ClassLabelMetrics& c : m.PerClass()) {
    if (c.gt_pixels == 0) continue;
    per_class[c.name] = {{"recall_pct", Round(100 * c.recall.value_or(0), 0.1)},
                         {"iou_pct", Round(100 * c.iou.value_or(0), 0.1)}};
  }
  return {{"global_pct", Round(100 * s.global_accuracy, 0.1)},
          {"class_average_recall_pct", Round(100 * s.class_average_recall, 0.1)},
          {"mean_iou_pct", Round(100 * s.mean_iou, 0.1)},
          {"per_class", per_class}};
}

std::map<std::string, std::string> ParseArgs(int argc, char** argv) {
  std::map<std::string, std::string> args;
  for (int i = 2; i + 1 < argc; i += 2) args[argv[i]] = argv[i + 1];
  return args;
}

std::string Arg(const std::map<std::string, std::string>& args, const std::string& name,
                const std::string& fallback) {
  const auto it = args.find(name);
  return it == args.end() ? fallback : it->second;
}

std::vector<int> FirstFrames(const Dataset& dataset, int count) {
  std::vector<int> frames;
  for (int i = 0; i < std::min(count, dataset.size()); ++i) frames.push_back(i);
  return frames;
}

int Accuracy(const std::map<std::string, std::string>& args) {
  const Dataset dataset = Dataset::Open(Arg(args, "--dataset", ""));
  const LabelSet labels = ResolveLabelSet(dataset, "");
  const TriangleMesh mesh = ReadPlyMesh(Arg(args, "--mesh", ""));
  const fs::path work = Arg(args, "--out", "/tmp/semap-semantic3d-bench");
  const std::vector<int> frames = FirstFrames(dataset, std::stoi(Arg(args, "--frames", "40")));
  const double strength = std::stod(Arg(args, "--strength", "1.6"));
  const double noise = std::stod(Arg(args, "--noise", "1.0"));
  const double max_depth_m = 30;

  // The image route: the image CRF, timed on crf_frames frames spread over the sequence.
  const int crf_count = std::min<int>(std::stoi(Arg(args, "--crf-frames", "4")), frames.size());
  std::vector<int> crf_frames;
  for (int k = 0; k < crf_count; ++k) crf_frames.push_back(frames[k * frames.size() / crf_count]);
  ImageCrfOptions crf_options;
  double segmentation_s = 0, image_build_s = 0, image_inference_s = 0;
  for (const int frame : frames) {
    const Frame f = dataset.LoadFrame(frame, {true, false, true});
    const ClassScores scores =
        SimulateScores(f.gt_labels, labels.num_classes(), strength, noise, 1000 + frame);
    const std::string name = FrameStem(frame);
    const fs::path labels_dir = work / "simulated_labels";  // the frame-labels layout
    WriteClassScores(ClassScoresPath(labels_dir, name), scores);
    cv::Mat unary(scores.height, scores.width, CV_8UC1);
    for (int i = 0; i < scores.width * scores.height; ++i) {
      const float* p = scores.p.data() + static_cast<size_t>(i) * scores.num_labels;
      unary.data[i] = static_cast<uint8_t>(std::max_element(p, p + scores.num_labels) - p);
    }
    WriteImage(LabelIndexPath(labels_dir, name), unary);
    if (std::find(crf_frames.begin(), crf_frames.end(), frame) == crf_frames.end()) continue;
    const ImageCrfResult r = LabelImageCrf(scores, f.left, crf_options);
    segmentation_s += r.segmentation_seconds;
    image_build_s += r.build_seconds;
    image_inference_s += r.expansion.seconds;
    WriteImage(LabelIndexPath(work / "image_crf", name), r.labels);
  }
  // Per frame, times every frame.
  const double per_frame = static_cast<double>(frames.size()) / crf_count;
  segmentation_s *= per_frame;
  image_build_s *= per_frame;
  image_inference_s *= per_frame;

  // The mesh route: registration once, then one vote and one CRF per fusion.
  FrameLabelSource source;
  source.dir = work / "simulated_labels";
  auto start = Clock::now();
  const MeshLabelAccumulator acc = AccumulateFrames(dataset, dataset.poses(), mesh, source, frames,
                                                    max_depth_m, labels, NullProgress());
  const double accumulate_s = Seconds(start);
  const uint8_t void_id = labels.void_id();
  std::vector<std::string> names = {"vote"};
  std::vector<std::vector<uint8_t>> labellings = {LabelByVote(mesh, acc, void_id).face_labels};
  nlohmann::json crf_runs = nlohmann::json::object();
  double average_build_s = 0, average_inference_s = 0;
  for (const ScoreFusion fusion :
       {ScoreFusion::kMax, ScoreFusion::kAverage, ScoreFusion::kWeighted}) {
    MeshLabellingOptions options;
    options.fusion = fusion;
    const MeshLabelling result = LabelByCrf(mesh, acc, options, void_id);
    names.push_back("crf_" + ToString(fusion));
    labellings.push_back(result.face_labels);
    crf_runs[ToString(fusion)] = result.crf;
    if (fusion == ScoreFusion::kAverage) {
      average_build_s = result.crf["build_s"];
      average_inference_s = result.crf["inference_s"];
    }
  }

  const LabelEvaluation e = EvaluateReprojection(dataset, dataset.poses(), mesh, labellings, source,
                                                 frames, max_depth_m, labels, NullProgress());
  FrameLabelSource crf_source;
  crf_source.dir = work / "image_crf";
  const LabelEvaluation on_crf_frames =
      EvaluateReprojection(dataset, dataset.poses(), mesh, labellings, crf_source, crf_frames,
                           max_depth_m, labels, NullProgress());
  nlohmann::json accuracy = {{"unary", Scores(e.image)}};
  nlohmann::json accuracy_crf_frames = {{"image_crf", Scores(on_crf_frames.image)}};
  nlohmann::json geometric = nlohmann::json::object();
  const TriangleMesh world = ReadPlyMesh(dataset.world_mesh().value());
  for (size_t m = 0; m < names.size(); ++m) {
    accuracy[names[m]] = Scores(e.meshes[m]);
    accuracy_crf_frames[names[m]] = Scores(on_crf_frames.meshes[m]);
    const GeometricLabelAccuracy g = EvaluateFaceLabels(mesh, labellings[m], world, 0.3, labels);
    geometric[names[m]] = Scores(g.confusion);
    geometric[names[m]]["matched_faces"] = g.matched_faces;
  }
  const double pixels = static_cast<double>(frames.size()) * dataset.image_size().area();
  const double image_total_s = segmentation_s + image_build_s + image_inference_s;
  const double mesh_total_s = accumulate_s + average_build_s + average_inference_s;
  const nlohmann::json report = {
      {"frames", frames.size()},
      {"mesh_faces", mesh.faces.size()},
      {"mesh_vertices", mesh.vertices.size()},
      {"coverage_pct", Round(100.0 * e.covered_pixels / e.gt_pixels, 0.1)},
      {"registered_pixels_pct", Round(100.0 * acc.registered_pixels() / pixels, 0.1)},
      {"reprojected_accuracy", accuracy},
      {"image_crf_frames", crf_frames},
      {"reprojected_accuracy_on_image_crf_frames", accuracy_crf_frames},
      {"faces_vs_world", geometric},
      {"crf", crf_runs},
      {"timing_s",
       {{"image_crf_segmentation", Round(segmentation_s, 0.001)},
        {"image_crf_energy", Round(image_build_s, 0.001)},
        {"image_crf_inference", Round(image_inference_s, 0.001)},
        {"mesh_registration", Round(accumulate_s, 0.001)},
        {"mesh_crf_energy", Round(average_build_s, 0.001)},
        {"mesh_crf_inference", Round(average_inference_s, 0.001)}}},
      {"inference_speedup", Round(image_inference_s / average_inference_s, 0.1)},
      {"end_to_end_speedup", Round(image_total_s / mesh_total_s, 0.1)}};
  std::printf("%s\n", report.dump(2).c_str());
  return 0;
}

// Splits the largest faces into four by their edge midpoints until the mesh has `target` faces
// (midpoints are not welded: the labelling needs no watertight mesh). Splitting the largest
// keeps the faces' sizes close to a fused mesh's.
TriangleMesh SplitLargestFaces(const TriangleMesh& in, size_t target) {
  TriangleMesh out;
  out.vertices = in.vertices;
  const size_t splits = target > in.faces.size() ? (target - in.faces.size() + 2) / 3 : 0;
  std::vector<std::pair<float, size_t>> by_area;
  for (size_t f = 0; f < in.faces.size(); ++f) {
    const Eigen::Vector3i& t = in.faces[f];
    const Eigen::Vector3f a = in.vertices[t[1]] - in.vertices[t[0]];
    const Eigen::Vector3f b = in.vertices[t[2]] - in.vertices[t[0]];
    by_area.emplace_back(-a.cross(b).norm(), f);
  }
  std::sort(by_area.begin(), by_area.end());
  std::vector<uint8_t> split(in.faces.size(), 0);
  for (size_t k = 0; k < std::min(splits, by_area.size()); ++k) split[by_area[k].second] = 1;
  for (size_t f = 0; f < in.faces.size(); ++f) {
    const Eigen::Vector3i& t = in.faces[f];
    if (!split[f]) {
      out.faces.push_back(t);
      continue;
    }
    const int m = static_cast<int>(out.vertices.size());
    for (int k = 0; k < 3; ++k) {
      out.vertices.push_back(0.5F * (in.vertices[t[k]] + in.vertices[t[(k + 1) % 3]]));
    }
    out.faces.emplace_back(t[0], m, m + 2);
    out.faces.emplace_back(m, t[1], m + 1);
    out.faces.emplace_back(m + 2, m + 1, t[2]);
    out.faces.emplace_back(m, m + 1, m + 2);
  }
  return out;
}

int Scale(const std::map<std::string, std::string>& args) {
  const Dataset dataset = Dataset::Open(Arg(args, "--dataset", ""));
  const LabelSet labels = ResolveLabelSet(dataset, "");
  const size_t target = std::stoul(Arg(args, "--faces", "1000000"));
  TriangleMesh mesh = ReadPlyMesh(dataset.world_mesh().value());
  mesh.face_labels.clear();
  mesh.face_instances.clear();
  while (mesh.faces.size() < target) mesh = SplitLargestFaces(mesh, target);
  const std::vector<int> frames = FirstFrames(dataset, std::stoi(Arg(args, "--frames", "150")));
  FrameLabelSource source;
  source.ground_truth = true;
  const double rss_before = StatusMib("VmRSS");
  auto start = Clock::now();
  const MeshLabelAccumulator acc =
      AccumulateFrames(dataset, dataset.poses(), mesh, source, frames, 30, labels, NullProgress());
  const double accumulate_s = Seconds(start);
  start = Clock::now();
  const MeshLabelling vote = LabelByVote(mesh, acc, labels.void_id());
  const double vote_s = Seconds(start);
  start = Clock::now();
  const MeshLabelling crf = LabelByCrf(mesh, acc, MeshLabellingOptions{}, labels.void_id());
  const double crf_s = Seconds(start);
  const nlohmann::json report = {
      {"frames", frames.size()},
      {"faces", mesh.faces.size()},
      {"vertices", mesh.vertices.size()},
      {"registration_s", Round(accumulate_s, 0.01)},
      {"registration_ms_per_frame", Round(1000 * accumulate_s / frames.size(), 0.1)},
      {"vote_s", Round(vote_s, 0.01)},
      {"crf_s", Round(crf_s, 0.01)},
      {"crf", crf.crf},
      {"unseen_faces_vote", vote.unseen_faces},
      {"accumulator_mib", Round(acc.bytes() / 1048576.0, 0.1)},
      {"rss_with_mesh_mib", Round(rss_before, 0.1)},
      {"peak_rss_mib", Round(StatusMib("VmHWM"), 0.1)}};
  std::printf("%s\n", report.dump(2).c_str());
  return 0;
}

}  // namespace
}  // namespace semap

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  const auto args = semap::ParseArgs(argc, argv);
  try {
    if (mode == "accuracy") return semap::Accuracy(args);
    if (mode == "scale") return semap::Scale(args);
  } catch (const semap::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "usage: %s accuracy|scale --dataset DIR [...] (see the source)\n", argv[0]);
  return 2;
}
