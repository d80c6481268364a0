#include "groundmap/groundmap_sequence.h"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "eval/label_metrics.h"
#include "io/atomic_file.h"
#include "io/label_image.h"
#include "io/pfm.h"
#include "io/ply.h"
#include "io/project.h"
#include "stereo/depth_sequence.h"

namespace semap {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

std::vector<uint8_t> ClassTable(const LabelSet& labels, const std::vector<std::string>& names,
                                const char* what) {
  std::vector<uint8_t> table(256, 0);
  for (const std::string& name : names) {
    const std::optional<uint8_t> id = labels.IdOf(name);
    if (!id)
      throw Error(std::string("groundmap: ") + what + " class '" + name + "' is not in " +
                  labels.name());
    table[*id] = 1;
  }
  return table;
}

cv::Mat Mask(const cv::Mat& labels, const std::vector<uint8_t>& table) {
  cv::Mat mask(labels.size(), CV_8UC1);
  for (int v = 0; v < labels.rows; ++v) {
    const uint8_t* in = labels.ptr<uint8_t>(v);
    uint8_t* out = mask.ptr<uint8_t>(v);
    for (int u = 0; u < labels.cols; ++u) out[u] = table[in[u]];
  }
  return mask;
}

std::string LabelSetName(const Dataset& dataset, const GroundMapSequenceOptions& options) {
  if (!options.label_set.empty()) return options.label_set;
  return dataset.gt_label_set().value_or("road13");
}

// Scores the map back-projected into frame `frame`: the scored pixels are those whose ground
// truth is a ground class and whose plane point lies in the frame's patch (up to the depth
// vote's range for that vote); each takes the label
// of the map cell its plane point falls in (unobserved cells count as unlabelled).
void ScoreFrame(const cv::Mat& gt, const GroundHomography& homography,
                const GroundMapOptions& map_options, const Pose& world_from_cam,
                const std::vector<uint8_t>& ground, const GroundMapSolution& solution,
                uint8_t void_id, const std::string& name, ConfusionMatrix& before,
                ConfusionMatrix& after) {
  cv::Mat scored(gt.size(), CV_8UC1, cv::Scalar(void_id));
  cv::Mat pred_unary(gt.size(), CV_8UC1, cv::Scalar(void_id));
  cv::Mat pred_crf(gt.size(), CV_8UC1, cv::Scalar(void_id));
  const double inv_cell = 1.0 / map_options.cell_m;
  // The part of the frame the map is built from: the depth vote stops nearer than the patch.
  const double far = map_options.vote == GroundMapOptions::Vote::kDepth
                         ? std::min(map_options.patch_far_m, map_options.depth_far_m)
                         : map_options.patch_far_m;
  for (int v = 0; v < gt.rows; ++v) {
    for (int u = 0; u < gt.cols; ++u) {
      const uint8_t g = gt.at<uint8_t>(v, u);
      if (!ground[g]) continue;
      const std::optional<Vec3> p = homography.PixelToCamera(u, v);
      if (!p || p->z() < map_options.patch_near_m || p->z() > far ||
          std::abs(p->x()) > map_options.patch_half_width_m) {
        continue;
      }
      const Vec3 w = world_from_cam * *p;
      const auto cx = static_cast<std::int64_t>(std::floor(w.x() * inv_cell));
      const auto cz = static_cast<std::int64_t>(std::floor(w.z() * inv_cell));
      scored.at<uint8_t>(v, u) = g;
      pred_unary.at<uint8_t>(v, u) = solution.Label(cx, cz, false);
      pred_crf.at<uint8_t>(v, u) = solution.Label(cx, cz, true);
    }
  }
  before.Add(scored, pred_unary, name);
  after.Add(scored, pred_crf, name);
}

}  // namespace

void GroundMapSequenceOptions::Check() const {
  map.Check();
  plane_fit.Check();
  if (!(camera_height_m > 0 && std::isfinite(camera_height_m))) {
    throw Error("groundmap: the camera height must be > 0");
  }
  if (height == Height::kStereo && !depth_dir) {
    throw Error("groundmap: the stereo camera height needs a depth folder");
  }
  if (first_frame < 0 || (end_frame >= 0 && end_frame <= first_frame)) {
    throw Error("groundmap: empty frame range");
  }
  if (eval_stride < 1) throw Error("groundmap: the evaluation stride must be >= 1");
  if (overview_max_side < 16) throw Error("groundmap: the overview must be >= 16 pixels");
}

nlohmann::json GroundMapSequenceSummary::ToJson() const {
  return {{"frames", frames},
          {"skipped", skipped},
          {"plane_fits", plane_fits},
          {"plane_fallbacks", plane_fallbacks},
          {"mean_height_m", mean_height_m},
          {"vote_ms_per_frame", vote_ms_per_frame},
          {"plane_ms_per_frame", plane_ms_per_frame},
          {"crf_seconds", crf_seconds},
          {"energy_before_crf", energy_before},
          {"energy_after_crf", energy_after},
          {"observed_cells", observed_cells},
          {"path_length_m", path_length_m},
          {"tiles", stats.tiles},
          {"peak_resident_tiles", stats.peak_resident_tiles},
          {"peak_resident_mb", stats.peak_resident_mb},
          {"tiles_written", stats.tiles_written},
          {"tiles_read", stats.tiles_read},
          {"evaluation", evaluation},
          {"top_down", top_down},
          {"outputs", outputs}};
}

GroundMapSequenceSummary BuildGroundMapSequence(const Dataset& dataset,
                                                const std::vector<Pose>& world_from_ref,
                                                const GroundMapSequenceOptions& options,
                                                const fs::path& out_dir, Progress& progress) {
  options.Check();
  if (static_cast<int>(world_from_ref.size()) != dataset.size()) {
    throw Error(dataset.root(), std::to_string(world_from_ref.size()) + " poses for " +
                                    std::to_string(dataset.size()) + " frames");
  }
  const LabelSet labels = LabelSet::Load(LabelSetName(dataset, options));
  const std::vector<uint8_t> plane_table = ClassTable(labels, options.plane_classes, "plane");
  const int end =
      options.end_frame < 0 ? dataset.size() : std::min(options.end_frame, dataset.size());
  std::vector<int> frames;
  GroundMapSequenceSummary summary;
  for (int k = options.first_frame; k < end; ++k) {
    if (std::find(options.skip.begin(), options.skip.end(), k) != options.skip.end()) {
      ++summary.skipped;
      continue;
    }
    if (!world_from_ref[k].matrix().allFinite()) {
      throw Error(dataset.root(), "pose of frame " + std::to_string(k) + " is not finite");
    }
    frames.push_back(k);
  }
  frames = options.labels.Available(frames);
  if (frames.empty()) throw Error(dataset.root(), "no frames (with labels) to map");
  EnsureWritableDir(out_dir);
  // Vote tiles of an earlier run would be mistaken for this run's.
  fs::remove_all(out_dir / project_files::kTiles);

  const PinholeCamera& camera = dataset.rig().left;
  const bool by_depth = options.map.vote == GroundMapOptions::Vote::kDepth;
  if (by_depth && !options.depth_dir && !dataset.has_gt_depth()) {
    throw Error(dataset.root(),
                "the depth vote needs depth maps (a depth folder, e.g. the project's depth "
                "stage) or use the flat-world vote (--vote homography)");
  }
  GroundMap map(labels, options.map, out_dir / project_files::kTiles);
  std::vector<GroundPlane> planes(dataset.size(), GroundPlane::Level(options.camera_height_m));
  double vote_ms = 0, plane_ms = 0, height_sum = 0;
  int planned = 0;  // frames with a plane
  const bool merge = !options.merge_votes.empty();
  for (const fs::path& votes : options.merge_votes) map.AddVotes(votes);
  progress.BeginStage("groundmap", static_cast<std::int64_t>(frames.size()));
  for (size_t i = 0; i < frames.size(); ++i) {
    const int k = frames[i];
    // A merge needs the planes of the frames it scores only.
    if (merge && (!options.evaluate || i % options.eval_stride != 0)) {
      progress.Advance();
      continue;
    }
    const cv::Mat frame_labels = LoadFrameLabels(dataset, options.labels, k, labels, false).labels;
    const auto t0 = Clock::now();
    // The vote's depth: the depth folder's map (the project's depth stage), else the dataset's
    // ground truth.
    cv::Mat vote_depth;
    if (by_depth) {
      vote_depth = options.depth_dir
                       ? ReadPfm(DepthMapPath(*options.depth_dir, k))
                       : dataset.LoadFrame(k, {.left = false, .right = false, .ground_truth = true})
                             .gt_depth;
      if (vote_depth.size() != frame_labels.size()) {
        throw Error(options.depth_dir ? DepthMapPath(*options.depth_dir, k) : dataset.root(),
                    "depth map of another size than the labels (frame " + std::to_string(k) + ")");
      }
    }
    if (options.height != GroundMapSequenceOptions::Height::kGiven) {
      cv::Mat depth, mask;
      if (options.height == GroundMapSequenceOptions::Height::kStereo) {
        depth = vote_depth.empty() ? ReadPfm(DepthMapPath(*options.depth_dir, k)) : vote_depth;
        mask = Mask(frame_labels, plane_table);
      } else {
        const Frame gt =
            dataset.LoadFrame(k, {.left = false, .right = false, .ground_truth = true});
        if (gt.gt_depth.empty() || gt.gt_labels.empty()) {
          throw Error(dataset.root(), "frame " + std::to_string(k) +
                                          " has no ground-truth depth and labels for the height");
        }
        depth = gt.gt_depth;
        mask = Mask(gt.gt_labels, plane_table);
      }
      if (depth.size() != mask.size()) {
        throw Error(DepthMapPath(options.depth_dir.value_or(dataset.root()), k),
                    "depth map of another size than the labels");
      }
      PlaneFitOptions fit_options = options.plane_fit;
      fit_options.seed += k;
      const std::optional<PlaneFit> fit = FitGroundPlane(depth, mask, camera, fit_options);
      if (fit) {
        planes[k] = fit->plane;
        ++summary.plane_fits;
      } else {
        ++summary.plane_fallbacks;
      }
    }
    const auto t1 = Clock::now();
    if (!merge) {
      map.AddFrame(frame_labels, camera, world_from_ref[k] * dataset.rig().reference_from_left,
                   planes[k], vote_depth);
    }
    const auto t2 = Clock::now();
    plane_ms += Ms(t0, t1);
    vote_ms += Ms(t1, t2);
    height_sum += planes[k].height;
    ++planned;
    progress.Advance();
  }
  progress.EndStage();
  summary.frames = static_cast<int>(frames.size());
  summary.vote_ms_per_frame = merge ? 0 : vote_ms / summary.frames;
  summary.plane_ms_per_frame = plane_ms / std::max(planned, 1);
  summary.mean_height_m = height_sum / std::max(planned, 1);
  std::vector<Pose> mapped;
  for (int k : frames) mapped.push_back(world_from_ref[k]);
  summary.path_length_m = PathLength(mapped);

  const GroundMapSolution solution = map.Solve(progress);
  map.WriteTiles();
  summary.stats = map.stats();
  summary.crf_seconds = solution.crf_seconds;
  summary.energy_before = solution.energy_before;
  summary.energy_after = solution.energy_after;
  summary.observed_cells = solution.observed_cells;

  const nlohmann::json metadata = {{"label_set", labels.name()},
                                   {"frames", summary.frames},
                                   {"path_length_m", summary.path_length_m},
                                   {"options", options.ToJson()}};
  summary.outputs = WriteGroundMap(solution, labels, metadata, options.max_image_cells,
                                   options.overview_max_side, out_dir);
  summary.outputs.push_back(project_files::kTiles);

  if (options.evaluate && dataset.has_gt_labels() &&
      dataset.gt_label_set().value_or("") == labels.name() && labels.has_void()) {
    const std::vector<uint8_t> ground = ClassTable(labels, options.ground_classes, "ground");
    ConfusionMatrix before(labels), after(labels);
    progress.BeginStage(
        "groundmap eval",
        static_cast<std::int64_t>((frames.size() + options.eval_stride - 1) / options.eval_stride));
    for (size_t i = 0; i < frames.size(); i += options.eval_stride) {
      const int k = frames[i];
      const Frame gt = dataset.LoadFrame(k, {.left = false, .right = false, .ground_truth = true});
      const Pose world_from_cam = world_from_ref[k] * dataset.rig().reference_from_left;
      const GroundHomography homography(camera, world_from_cam, planes[k]);
      char name[16];
      std::snprintf(name, sizeof(name), "%06d", k);
      ScoreFrame(gt.gt_labels, homography, options.map, world_from_cam, ground, solution,
                 labels.void_id(), name, before, after);
      progress.Advance();
    }
    progress.EndStage();
    summary.evaluation = {{"scored_pixels",
                           "ground truth in ground_classes, plane point in the "
                           "frame's patch"},
                          {"ground_classes", options.ground_classes},
                          {"before_crf", before.ToJson()},
                          {"after_crf", after.ToJson()}};
  }
  if (options.evaluate && dataset.world_mesh() &&
      dataset.gt_label_set().value_or("") == labels.name() && solution.observed_cells > 0) {
    // From above, against the world itself: what the back-projection cannot see.
    progress.BeginStage("groundmap top-down eval", 1);
    const TopDownTruth truth = RenderTopDown(ReadPlyMesh(*dataset.world_mesh()), solution);
    std::vector<Eigen::Vector3d> path;  // the cameras, for the figures by distance
    for (const Pose& pose : mapped) {
      path.push_back((pose * dataset.rig().reference_from_left).translation());
    }
    summary.top_down = EvaluateTopDown(solution, truth, labels, {}, path);
    summary.outputs.push_back(WriteTopDownTruth(solution, truth, labels, out_dir));
    progress.Advance();
    progress.EndStage();
  }
  if (!summary.evaluation.is_null() || !summary.top_down.is_null()) {
    nlohmann::json evaluation = summary.evaluation;
    if (!summary.top_down.is_null()) evaluation["top_down"] = summary.top_down;
    WriteTextFileAtomically(out_dir / project_files::kEvaluation, evaluation.dump(2) + "\n");
    summary.outputs.push_back(project_files::kEvaluation);
  }
  WriteTextFileAtomically(out_dir / project_files::kSummary, summary.ToJson().dump(2) + "\n");
  summary.outputs.push_back(project_files::kSummary);
  return summary;
}

}  // namespace semap
