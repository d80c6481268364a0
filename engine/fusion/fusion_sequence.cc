#include "fusion/fusion_sequence.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/logging.h"
#include "eval/mesh_metrics.h"
#include "io/pfm.h"
#include "io/ply.h"
#include "io/project.h"
#include "stereo/depth_sequence.h"

namespace semap {

nlohmann::json FusionSequenceSummary::ToJson() const {
  nlohmann::json j = {{"frames", frames},
                      {"skipped", skipped},
                      {"warnings", warnings},
                      {"vertices", totals.vertices},
                      {"faces", totals.faces},
                      {"tiles", totals.tiles},
                      {"tile_writes", totals.tile_writes},
                      {"tile_reloads", totals.tile_reloads},
                      {"peak_blocks", totals.peak_blocks},
                      {"integration_ms_per_frame", integration_ms_per_frame},
                      {"mesh_seconds", totals.mesh_seconds}};
  if (!accuracy.is_null()) j["accuracy"] = accuracy;
  return j;
}

FusionSequenceSummary FuseSequence(const Dataset& dataset, const std::vector<Pose>& world_from_ref,
                                   const FusionSequenceOptions& options,
                                   const std::filesystem::path& out_dir, Progress& progress) {
  options.fusion.Check();
  if (static_cast<int>(world_from_ref.size()) != dataset.size()) {
    throw Error(dataset.root(), std::to_string(world_from_ref.size()) + " poses for " +
                                    std::to_string(dataset.size()) + " frames");
  }
  if (!options.depth_dir && !dataset.has_gt_depth()) {
    throw Error(dataset.root(), "has no ground-truth depth; give a folder of depth maps");
  }
  const int first = std::clamp(options.first_frame, 0, dataset.size());
  const int end =
      options.end_frame < 0 ? dataset.size() : std::min(options.end_frame, dataset.size());
  const bool evaluate = options.evaluate && dataset.world_mesh() && dataset.has_gt_depth();
  const PinholeCamera& camera = dataset.rig().left;
  const double max_depth = options.fusion.tsdf.max_depth_m;
  const bool by_sigma = options.fusion.tsdf.weighting == TsdfOptions::Weighting::kSigma;

  RollingTsdf fusion(options.fusion, out_dir);
  const bool merge = !options.merge_tiles.empty();
  if (merge) fusion.AddTiles(options.merge_tiles);
  SurfaceSampler visible(options.fusion.tsdf.voxel_m);
  std::vector<Eigen::Vector3d> cameras;  // of the fused frames, for the figures by distance
  FusionSequenceSummary summary;
  double ms = 0;
  auto skip = [&](int frame, const std::string& problem) {
    LogWarning("fusion: frame " + std::to_string(frame) + ": " + problem + "; skipped");
    summary.warnings.push_back({{"frame", frame}, {"problem", problem}});
    ++summary.skipped;
  };
  progress.BeginStage("fusion", std::max(0, end - first));
  for (int i = first; i < end; ++i) {
    progress.Advance();
    if (std::find(options.skip.begin(), options.skip.end(), i) != options.skip.end()) {
      ++summary.skipped;
      continue;
    }
    if (merge) {  // the frames a segment fused: score the mesh against what they saw
      if (options.depth_dir && !std::filesystem::exists(DepthMapPath(*options.depth_dir, i))) {
        continue;
      }
      ++summary.frames;
      if (!evaluate) continue;
      const Frame frame =
          dataset.LoadFrame(i, {.left = false, .right = false, .ground_truth = true});
      const Pose world_from_left = world_from_ref[i] * dataset.rig().reference_from_left;
      visible.Add(frame.gt_depth, camera, world_from_left, max_depth);
      cameras.push_back(world_from_left.translation());
      continue;
    }
    const Frame frame = dataset.LoadFrame(
        i, {.left = true, .right = false, .ground_truth = !options.depth_dir || evaluate});
    cv::Mat depth = frame.gt_depth;
    cv::Mat sigma;
    std::filesystem::path source = dataset.frames()[i].gt_depth.value_or("");
    if (options.depth_dir) {
      source = DepthMapPath(*options.depth_dir, i);
      if (!std::filesystem::exists(source)) {
        skip(i, "no depth map " + source.string());
        continue;
      }
      depth = ReadPfm(source);
      if (by_sigma) {
        const std::filesystem::path sigma_file = DepthSigmaPath(*options.depth_dir, i);
        if (!std::filesystem::exists(sigma_file)) {
          throw Error(sigma_file, "missing: sigma weighting needs the depth stage's sigma maps");
        }
        sigma = ReadPfm(sigma_file);
        if (sigma.type() != CV_32FC1 || sigma.size() != depth.size()) {
          throw Error(sigma_file, "is not a one-channel map of the depth map's size");
        }
      }
    }
    if (depth.type() != CV_32FC1 || depth.size() != dataset.image_size()) {
      throw Error(source, "depth map is " + std::to_string(depth.cols) + "x" +
                              std::to_string(depth.rows) + " with " +
                              std::to_string(depth.channels()) + " channel(s); expected " +
                              std::to_string(camera.width) + "x" + std::to_string(camera.height) +
                              " with 1");
    }
    const Pose world_from_left = world_from_ref[i] * dataset.rig().reference_from_left;
    if (dataset.DriveRange(i).first == i) fusion.StartDrive();
    const FrameOutcome outcome =
        fusion.Integrate(depth, frame.left, camera, world_from_left, sigma);
    if (!outcome.fused) {
      skip(i, outcome.problem);
      continue;
    }
    ++summary.frames;
    ms += outcome.ms;
    if (evaluate) {
      visible.Add(frame.gt_depth, camera, world_from_left, max_depth);
      cameras.push_back(world_from_left.translation());
    }
  }
  progress.EndStage();
  summary.totals = fusion.Finish(progress);
  summary.integration_ms_per_frame = summary.frames > 0 ? ms / summary.frames : 0;
  if (evaluate) {
    const TriangleMesh world = ReadPlyMesh(*dataset.world_mesh());
    const TriangleMesh mesh = ReadPlyMesh(out_dir / project_files::kMesh);
    summary.accuracy =
        EvaluateMesh(mesh, world, visible.Points(), 1.5 * options.fusion.tsdf.voxel_m, cameras)
            .ToJson();
  }
  return summary;
}

}  // namespace semap
