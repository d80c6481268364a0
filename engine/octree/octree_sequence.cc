#include "octree/octree_sequence.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/label_set.h"
#include "core/logging.h"
#include "io/atomic_file.h"
#include "io/kitti.h"
#include "io/pfm.h"
#include "io/ply.h"
#include "io/project.h"
#include "octree/octree_eval.h"
#include "stereo/depth_sequence.h"

namespace semap {

void BackProjectLabelled(const cv::Mat& depth, const cv::Mat& labels, const ClassScores* scores,
                         const PinholeCamera& camera, const Pose& world_from_cam, int stride,
                         double max_depth_m, std::vector<Eigen::Vector3f>& points,
                         std::vector<std::uint8_t>& point_labels,
                         std::vector<float>& point_scores) {
  const Eigen::Matrix3f rotation = world_from_cam.linear().cast<float>();
  const Eigen::Vector3f translation = world_from_cam.translation().cast<float>();
  for (int v = 0; v < depth.rows; v += stride) {
    const float* row = depth.ptr<float>(v);
    for (int u = 0; u < depth.cols; u += stride) {
      const float z = row[u];
      if (!(z > 0) || z > max_depth_m) continue;
      const Eigen::Vector3f p = camera.Unproject(u, v, z).cast<float>();
      points.push_back(rotation * p + translation);
      if (!labels.empty()) point_labels.push_back(labels.at<std::uint8_t>(v, u));
      if (scores != nullptr) {
        const auto pixel = scores->pixel(u, v);
        point_scores.insert(point_scores.end(), pixel.begin(), pixel.end());
      }
    }
  }
}

InsertStats InsertVelodyneScan(SemanticOctree& octree, std::span<const Eigen::Vector4f> scan,
                               const Pose& world_from_velo) {
  const Eigen::Matrix3f rotation = world_from_velo.linear().cast<float>();
  const Eigen::Vector3f translation = world_from_velo.translation().cast<float>();
  std::vector<Eigen::Vector3f> points;
  points.reserve(scan.size());
  for (const Eigen::Vector4f& p : scan) points.push_back(rotation * p.head<3>() + translation);
  return octree.Insert(world_from_velo.translation(), points);
}

void OctreeSequenceOptions::Check() const {
  octree.Check();
  crf.Check();
  if (stride < 1) throw Error("octree: stride must be >= 1");
  if (!(max_depth_m > 0)) throw Error("octree: max_depth_m must be > 0");
  if (eval_stride < 1) throw Error("octree: eval_stride must be >= 1");
  if (labels && (scores_dir || gt_labels)) {
    throw Error("octree: label points by a label source or by scores / ground truth, not both");
  }
  if (lidar && (scores_dir || gt_labels || labels)) {
    throw Error("octree: LiDAR scans carry no class scores; drop scores / ground-truth labels");
  }
}

nlohmann::json OctreeSequenceSummary::ToJson() const {
  nlohmann::json j = {{"frames", frames},
                      {"skipped", skipped},
                      {"points", points},
                      {"labelled_points", labelled_points},
                      {"insert_ms_per_frame", insert_ms_per_frame},
                      {"tree", tree},
                      {"outputs", outputs}};
  if (!crf.is_null()) j["crf"] = crf;
  if (!evaluation.is_null()) j["evaluation"] = evaluation;
  return j;
}

namespace {

std::filesystem::path ScoresPath(const std::filesystem::path& dir, int frame) {
  const std::filesystem::path npz = DepthMapPath(dir, frame).replace_extension(".npz");
  if (std::filesystem::exists(npz)) return npz;
  return std::filesystem::path(npz).replace_extension(".npy");
}

}  // namespace

OctreeSequenceSummary BuildOctreeSequence(const Dataset& dataset,
                                          const std::vector<Pose>& world_from_ref,
                                          const OctreeSequenceOptions& options,
                                          const std::filesystem::path& out_dir,
                                          Progress& progress) {
  options.Check();
  if (static_cast<int>(world_from_ref.size()) != dataset.size()) {
    throw Error(dataset.root(), std::to_string(world_from_ref.size()) + " poses for " +
                                    std::to_string(dataset.size()) + " frames");
  }
  if (options.lidar && !dataset.cam_from_velo()) {
    throw Error(dataset.root(), "has no velodyne calibration (Tr in calib.txt)");
  }
  if (!options.lidar && !options.depth_dir && !dataset.has_gt_depth()) {
    throw Error(dataset.root(), "has no ground-truth depth; give a folder of depth maps");
  }
  if (options.gt_labels && !dataset.has_gt_labels()) {
    throw Error(dataset.root(), "has no ground-truth labels");
  }
  const LabelSet label_set = LabelSet::Load(dataset.gt_label_set().value_or("road13"));
  const int k = label_set.num_classes();
  const int first = std::clamp(options.first_frame, 0, dataset.size());
  const int end =
      options.end_frame < 0 ? dataset.size() : std::min(options.end_frame, dataset.size());
  const PinholeCamera& camera = dataset.rig().left;
  EnsureWritableDir(out_dir);

  SemanticOctree octree(options.octree, k, label_set.name());
  OctreeSequenceSummary summary;
  double ms = 0;
  std::vector<Eigen::Vector3d> cameras;  // of the inserted frames, for the scores by distance
  std::vector<Eigen::Vector3f> points;
  std::vector<std::uint8_t> labels;
  std::vector<float> scores;
  const bool merge = !options.merge_trees.empty();
  bool labelled = false;  // some leaf holds class scores
  for (const std::filesystem::path& path : options.merge_trees) {
    const SemanticOctree part = SemanticOctree::Read(path);
    labelled = labelled || part.Stats()["labelled_leaves"].get<std::int64_t>() > 0;
    octree.Add(part);
  }
  progress.BeginStage("octree", std::max(0, end - first));
  for (int i = first; i < end; ++i) {
    progress.Advance();
    if (merge) {  // the frames a segment inserted: their cameras, for the scores by distance
      const bool left_out =
          std::find(options.skip.begin(), options.skip.end(), i) != options.skip.end();
      if (left_out || !world_from_ref[i].matrix().allFinite()) continue;
      ++summary.frames;
      cameras.push_back((world_from_ref[i] * dataset.rig().reference_from_left).translation());
      continue;
    }
    const bool skipped =
        std::find(options.skip.begin(), options.skip.end(), i) != options.skip.end();
    if (skipped || !world_from_ref[i].matrix().allFinite()) {
      ++summary.skipped;
      continue;
    }
    InsertStats stats;
    if (options.lidar) {
      const auto& scan_path = dataset.frames()[i].velodyne;
      if (!scan_path) {
        LogWarning("octree: frame " + std::to_string(i) + " has no velodyne scan; skipped");
        ++summary.skipped;
        continue;
      }
      const auto scan = ReadVelodyneScan(*scan_path);
      stats = InsertVelodyneScan(octree, scan, world_from_ref[i] * *dataset.cam_from_velo());
    } else {
      const Frame frame = dataset.LoadFrame(
          i,
          {.left = false, .right = false, .ground_truth = !options.depth_dir || options.gt_labels});
      cv::Mat depth = frame.gt_depth;
      if (options.depth_dir) {
        const std::filesystem::path path = DepthMapPath(*options.depth_dir, i);
        if (!std::filesystem::exists(path)) {
          LogWarning("octree: frame " + std::to_string(i) + ": no depth map " + path.string());
          ++summary.skipped;
          continue;
        }
        depth = ReadPfm(path);
      }
      if (depth.type() != CV_32FC1 || depth.size() != dataset.image_size()) {
        throw Error(dataset.frames()[i].left,
                    "depth map of frame " + std::to_string(i) + " does not match the images");
      }
      std::optional<ClassScores> frame_scores;
      cv::Mat frame_labels = options.gt_labels ? frame.gt_labels : cv::Mat();
      if (options.labels && !options.labels->Available({i}).empty()) {
        FrameLabels loaded = LoadFrameLabels(dataset, *options.labels, i, label_set);
        frame_scores = std::move(loaded.scores);
        if (!frame_scores) frame_labels = loaded.labels;
      } else if (options.scores_dir) {
        const std::filesystem::path path = ScoresPath(*options.scores_dir, i);
        frame_scores = ReadClassScores(path, k);
        if (frame_scores->width != depth.cols || frame_scores->height != depth.rows) {
          throw Error(path, "class scores are not the size of the images");
        }
      }
      if (frame_scores) frame_labels = cv::Mat();
      const Pose world_from_left = world_from_ref[i] * dataset.rig().reference_from_left;
      points.clear();
      labels.clear();
      scores.clear();
      BackProjectLabelled(depth, frame_labels, frame_scores ? &*frame_scores : nullptr, camera,
                          world_from_left, options.stride, options.max_depth_m, points, labels,
                          scores);
      const Eigen::Vector3d origin = world_from_left.translation();
      stats = frame_scores      ? octree.Insert(origin, points, scores)
              : !labels.empty() ? octree.InsertLabelled(origin, points, labels)
                                : octree.Insert(origin, points);
    }
    ++summary.frames;
    cameras.push_back((world_from_ref[i] * dataset.rig().reference_from_left).translation());
    summary.points += stats.points;
    summary.labelled_points += stats.labelled_points;
    ms += stats.ms;
  }
  progress.EndStage();
  octree.UpdateInner();
  summary.insert_ms_per_frame = summary.frames > 0 ? ms / summary.frames : 0;

  labelled = labelled || summary.labelled_points > 0;
  const bool evaluate =
      options.evaluate && dataset.world_mesh() && dataset.has_gt_depth() && dataset.has_gt_labels();
  auto label_accuracy = [&] {
    LabelAccuracy accuracy(k);
    for (int i = first; i < end; i += options.eval_stride) {
      const Frame frame =
          dataset.LoadFrame(i, {.left = false, .right = false, .ground_truth = true});
      accuracy.AddView(octree, frame.gt_labels, frame.gt_depth, camera,
                       world_from_ref[i] * dataset.rig().reference_from_left);
    }
    return accuracy.ToJson();
  };
  if (evaluate) {
    summary.evaluation["occupancy"] =
        EvaluateOccupancy(octree, ReadPlyMesh(*dataset.world_mesh()), 200000, cameras).ToJson();
    if (labelled) summary.evaluation["labels_before_crf"] = label_accuracy();
  }
  if (options.run_crf && labelled) {
    summary.crf = RunOctreeCrf(octree, options.crf, progress).ToJson();
    if (evaluate) summary.evaluation["labels_after_crf"] = label_accuracy();
  }
  summary.tree = octree.Stats();

  std::vector<std::array<std::uint8_t, 3>> colors;
  for (const Label& label : label_set.classes()) colors.push_back(label.color);
  octree.WriteOt(out_dir / project_files::kOctoMap);
  octree.Write(out_dir / project_files::kSemanticOctree);
  octree.WriteLabelledPly(out_dir / project_files::kLabelledVoxels, colors);
  summary.outputs = {project_files::kOctoMap, project_files::kSemanticOctree,
                     project_files::kLabelledVoxels};
  return summary;
}

}  // namespace semap
