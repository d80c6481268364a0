#include "cli_options.h"

#include <array>
#include <charconv>
#include <cstdio>
#include <memory>
#include <string_view>

#include "core/error.h"
#include "core/logging.h"
#include "io/project.h"

namespace semap::app {

void AddStereoOptions(CLI::App& cmd, StereoOptions& options) {
  cmd.add_option("--num-disparities", options.num_disparities,
                 "disparity search range, a multiple of 16 (pixels)")
      ->capture_default_str();
  cmd.add_option("--block-size", options.block_size, "SGBM block size, odd 1..11")
      ->capture_default_str();
  cmd.add_option("--uniqueness", options.uniqueness_ratio, "uniqueness ratio, percent")
      ->capture_default_str();
  cmd.add_option("--lr-max-diff", options.left_right_max_diff,
                 "left-right check tolerance in pixels (negative: off)")
      ->capture_default_str();
  AddChoice(cmd, "--stereo-mode", options.mode, StereoOptions::kModeNames, "SGBM variant");
  AddChoice(cmd, "--subpixel", options.subpixel, StereoOptions::kSubpixelNames,
            "sub-pixel disparity: OpenCV's parabola, or the equiangular fit through the same "
            "costs (less pull towards integers)");
  cmd.add_option("--max-depth", options.max_depth_m, "largest valid depth, metres")
      ->capture_default_str();
  DisparityRefineOptions& r = options.refine;
  cmd.add_option("--min-confidence", r.min_confidence,
                 "drop disparities of lower confidence (texture x agreement with the 5x5 median x "
                 "5x5 disparity range; stereo/refine.h)")
      ->capture_default_str();
  cmd.add_flag("--fill", r.fill,
               "fill invalid pixels along each row from the farther of the two valid sides "
               "(100 % density; filled pixels get confidence 0)");
  cmd.add_option("--texture-grey", r.texture_grey,
                 "texture confidence scale: mean |dI/dx| (grey levels) at 63 %")
      ->capture_default_str();
  cmd.add_option("--disparity-sigma", r.disparity_sigma_px,
                 "disparity noise at confidence 1, pixels (for the depth sigma maps)")
      ->capture_default_str();
}

void AddDepthConsistencyOptions(CLI::App& cmd, DepthConsistencyOptions& options) {
  cmd.add_option("--multiview", options.neighbours,
                 "test each depth map against this many frames on either side, through the "
                 "poses; keep the depths they confirm (0: off)")
      ->capture_default_str();
  cmd.add_option("--multiview-sigma", options.agree_sigma,
                 "a neighbour confirms a depth within this many combined depth sigmas")
      ->capture_default_str();
  cmd.add_option("--multiview-agree", options.min_agree,
                 "neighbours that must confirm a depth (fewer where fewer see it)")
      ->capture_default_str();
  cmd.add_flag("!--multiview-no-average", options.average,
               "keep each frame's own depth instead of averaging the confirming ones");
}

void AddOdometryOptions(CLI::App& cmd, OdometryOptions& options) {
  cmd.add_flag("!--no-ba", options.bundle_adjustment,
               "frame-to-frame PnP only, without windowed bundle adjustment");
  cmd.add_option("--window", options.window, "bundle adjustment window, frames")
      ->capture_default_str();
  cmd.add_option("--ba-iterations", options.bundle.max_iterations,
                 "bundle adjustment iterations per frame")
      ->capture_default_str();
}

void AddSynthOptions(CLI::App& cmd, SynthOptions& options) {
  cmd.add_option("--frames", options.frames, "number of stereo frames")->capture_default_str();
  cmd.add_option("--seed", options.seed, "world seed (same seed and options: identical output)")
      ->capture_default_str();
  cmd.add_option("--trajectory", options.trajectory,
                 "KITTI poses file; the street follows this real trajectory")
      ->check(CLI::ExistingFile);
  cmd.add_flag("--moving-vehicles", options.moving_vehicles, "add vehicles driving the other way");
  cmd.add_flag("--reverse", options.reverse,
               "the drive back: the same world (same other options) driven from the last frame "
               "to the first in the opposite lane, its poses in the same world frame, so that "
               "the two drives make one map area (docs/scale.md)");
  cmd.add_option("--speed", options.speed_mps, "vehicle speed of a generated path, m/s")
      ->capture_default_str();
  cmd.add_option("--noise", options.sensor_noise_sigma, "sensor noise sigma, grey levels")
      ->capture_default_str();
  cmd.add_flag("--exposure-changes", options.exposure_changes, "vary exposure between frames");
  // The camera follows the image size (the same view at another resolution), so the size is
  // applied once both are parsed.
  auto size = std::make_shared<std::array<int, 2>>(std::array{options.width, options.height});
  cmd.add_option("--width", (*size)[0], "image width, pixels (the camera is scaled with it)")
      ->capture_default_str();
  cmd.add_option("--height", (*size)[1], "image height, pixels (the camera is scaled with it)")
      ->capture_default_str();
  cmd.parse_complete_callback([&options, size] { options.Resize((*size)[0], (*size)[1]); });
}

void AddFusionOptions(CLI::App& cmd, FusionOptions& options) {
  cmd.add_option("--voxel", options.tsdf.voxel_m, "TSDF voxel size, metres")->capture_default_str();
  cmd.add_option("--truncation", options.tsdf.truncation_voxels, "truncation distance, voxels")
      ->capture_default_str();
  cmd.add_option("--fusion-max-depth", options.tsdf.max_depth_m,
                 "depths beyond this are not fused, metres")
      ->capture_default_str();
  AddChoice(cmd, "--weighting", options.tsdf.weighting, TsdfOptions::kWeightingNames,
            "TSDF observation weight");
  cmd.add_option("--sigma-ref", options.tsdf.sigma_ref_m,
                 "with --weighting sigma: the depth sigma of weight 1, metres")
      ->capture_default_str();
  cmd.add_option("--sigma-truncation", options.tsdf.sigma_truncation,
                 "with --weighting sigma: truncation at least this many depth sigmas")
      ->capture_default_str();
  cmd.add_option("--tile", options.tile_m, "side of the rolling grid's tiles, metres")
      ->capture_default_str();
  AddChoice(cmd, "--mesh", options.mesh, FusionOptions::kMeshNames, "surface extraction");
  cmd.add_option("--max-jump", options.max_jump_m,
                 "skip frames whose camera jumps farther than this per frame, metres")
      ->capture_default_str();
}

void AddSemantic3dOptions(CLI::App& cmd, Semantic3dOptions& options, std::string& labels,
                          const std::string& prefix) {
  const std::string p = "--" + prefix;
  cmd.add_option(prefix.empty() ? "--labels" : "--mesh-labels", labels,
                 "frame labels for the mesh: auto | gt | project | annotations (hand labels) | a "
                 "folder with index/ and/or scores/")
      ->capture_default_str();
  AddChoice(cmd, p + "method", options.labelling.method, MeshLabellingOptions::kMethodNames,
            "face vote, or a CRF on the mesh vertices");
  AddChoice(cmd, p + "fusion", options.labelling.fusion, MeshLabellingOptions::kFusionNames,
            "mesh CRF unary from the registered pixels' scores");
  cmd.add_option(p + "max-depth", options.labelling.max_depth_m,
                 "pixels seeing the mesh deeper than this are not used, metres")
      ->capture_default_str();
  cmd.add_option(p + "potts", options.labelling.potts_weight, "mesh CRF Potts weight")
      ->capture_default_str();
  cmd.add_option(p + "sigma", options.labelling.potts_sigma_m,
                 "mesh CRF: Potts weight falls as exp(-d^2 / 2 sigma^2) with edge length d, metres")
      ->capture_default_str();
  cmd.add_option(p + "frame-stride", options.frame_stride, "label the mesh from every N-th frame")
      ->capture_default_str();
  cmd.add_option(p + "eval-stride", options.eval_stride,
                 "score against ground truth on every N-th frame")
      ->capture_default_str();
}

void AddGroundmapOptions(CLI::App& cmd, GroundMapSequenceOptions& options, std::string& labels,
                         const std::string& prefix) {
  const std::string p = "--" + prefix;
  GroundMapOptions& map = options.map;
  cmd.add_option(p + "labels", labels,
                 "frame labels: auto | gt | project | annotations (hand labels) | a folder with "
                 "index/%06d.png")
      ->capture_default_str();
  cmd.add_option(p + "cell", map.cell_m, "map cell side, metres")->capture_default_str();
  cmd.add_option(p + "far", map.patch_far_m, "frontal patch: forward extent, metres")
      ->capture_default_str();
  cmd.add_option(p + "half-width", map.patch_half_width_m, "frontal patch: half width, metres")
      ->capture_default_str();
  AddChoice(cmd, p + "weighting", map.weighting, GroundMapOptions::kWeightingNames,
            "vote weight c_t, 1 or (distance) 1 / (1 + (d / weight-distance)^2)");
  cmd.add_option(p + "weight-distance", map.weight_distance_m,
                 "distance at which a pixel's weight halves, metres")
      ->capture_default_str();
  AddChoice(cmd, p + "vote", map.vote, GroundMapOptions::kVoteNames,
            "how a pixel finds its cell: depth (its 3D point: ground points at their cell, "
            "objects at their footprint) or homography (the published flat-world vote)");
  cmd.add_option(p + "ground-band", map.ground_band_m,
                 "depth vote: points within this height of the plane are ground, metres")
      ->capture_default_str();
  cmd.add_option(p + "footprint-weight", map.footprint_weight,
                 "depth vote: weight of a point above the band, voting at its footprint")
      ->capture_default_str();
  cmd.add_option(p + "depth-far", map.depth_far_m,
                 "depth vote: no pixel votes whose ground point is farther ahead, metres")
      ->capture_default_str();
  cmd.add_option(p + "footprint-offset", map.footprint_offset_m,
                 "depth vote: a point above the band votes this far behind itself, away from the "
                 "camera (its surface is the footprint's near edge), metres")
      ->capture_default_str();
  cmd.add_option(p + "overhang", map.overhang_m,
                 "depth vote: ground seen under an object, within this distance of its footprint, "
                 "does not vote, metres (0: off)")
      ->capture_default_str();
  cmd.add_option(p + "gamma", map.gamma, "map CRF Potts weight")->capture_default_str();
  cmd.add_option(p + "connectivity", map.connectivity, "map CRF grid: 4 or 8")
      ->capture_default_str();
  cmd.add_flag("!" + p + "no-crf", map.run_crf, "label cells by their vote alone");
  cmd.add_option(p + "tile", map.tile_cells, "tile side, cells")->capture_default_str();
  cmd.add_option(p + "margin", map.crf_margin_cells, "CRF overlap with neighbouring tiles, cells")
      ->capture_default_str();
  cmd.add_option(p + "keep-radius", map.keep_radius_m,
                 "tiles farther than this from the camera are written out, metres")
      ->capture_default_str();
  AddChoice(cmd, p + "height", options.height, GroundMapSequenceOptions::kHeightNames,
            "camera height: given, a plane fit to the depth stage's road points, or the ground "
            "truth's");
  cmd.add_option(p + "camera-height", options.camera_height_m,
                 "given camera height above the ground, metres")
      ->capture_default_str();
  cmd.add_option(p + "eval-stride", options.eval_stride,
                 "score the back-projected map on every N-th frame")
      ->capture_default_str();
}

void AddProjectArgs(CLI::App& cmd, ProjectArgs& args, const std::string& project_help) {
  cmd.add_option("PROJECT", args.project, project_help)->required();
  cmd.add_option("--dataset", args.dataset, "dataset (default: the project's, from its manifest)");
  cmd.add_option("--poses", args.poses, kPosesHelp)->capture_default_str();
  cmd.add_option("--frames", args.frames, "frame range A:B (B exclusive)")->capture_default_str();
}

Dataset OpenCommandDataset(const std::filesystem::path& project, const std::string& dataset_arg) {
  if (!dataset_arg.empty()) return Dataset::Open(dataset_arg);
  const Project opened = Project::Open(project);
  if (!opened.dataset().contains("path")) {
    throw Error(opened.manifest_path(), "names no dataset; give --dataset");
  }
  return Dataset::Open(opened.dataset()["path"].get<std::string>());
}

std::vector<Pose> CommandPoses(const std::string& poses_arg, const Dataset& dataset,
                               const std::filesystem::path& project) {
  std::optional<Project> opened;
  if (Project::Exists(project)) opened = Project::Open(project);
  return PoseSource{poses_arg}.Resolve(opened ? &*opened : nullptr, &dataset);
}

std::filesystem::path ProjectDepthDir(const std::filesystem::path& project,
                                      const std::string& alternatives) {
  if (!Project::Exists(project) || !Project::Open(project).Has(stage_names::kDepth)) {
    throw Error(project, "has no depth stage; give " + alternatives);
  }
  return ProjectLayout(project).DepthDir();
}

std::pair<int, int> ParseFrameRange(const std::string& text) {
  // A whole non-negative number; an empty part is `empty` when that is not negative (":B").
  const auto number = [&text](std::string_view part, int empty) {
    if (part.empty() && empty >= 0) return empty;
    int value = -1;
    const auto [end, error] = std::from_chars(part.data(), part.data() + part.size(), value);
    if (error != std::errc() || end != part.data() + part.size() || value < 0) {
      throw Error("--frames '" + text + "': expected A:B, A: or N (frame numbers from 0)");
    }
    return value;
  };
  const std::string_view all = text;
  const size_t colon = all.find(':');
  if (colon == std::string_view::npos) {
    const int n = number(all, -1);
    return {n, n + 1};
  }
  // "A:" runs to the end (-1); the end is exclusive.
  const int first = number(all.substr(0, colon), 0);
  const std::string_view last = all.substr(colon + 1);
  return {first, last.empty() ? -1 : number(last, -1)};
}

void AddImageCrfOptions(CLI::App& cmd, ImageCrfOptions& o, const std::string& prefix) {
  const std::string p = "--" + prefix;
  cmd.add_option(p + "neighbourhood", o.neighbourhood, "CRF grid: 4 or 8")->capture_default_str();
  cmd.add_option(p + "theta-p", o.theta_p, "contrast-independent Potts cost")
      ->capture_default_str();
  cmd.add_option(p + "theta-v", o.theta_v, "contrast-dependent Potts cost")->capture_default_str();
  cmd.add_option(p + "theta-beta", o.theta_beta, "contrast scale (0 = from the image)")
      ->capture_default_str();
  cmd.add_option(p + "boundary-costs", o.boundary_costs,
                 "class-weighted Potts: one cost per class, comma-separated (a boundary between "
                 "classes a and b costs (a + b) / 2 times the Potts weight; default 1 each)")
      ->delimiter(',')
      ->allow_extra_args(false);
  cmd.add_option(p + "pn-theta-p", o.pn_theta_p, "Robust P^N: constant part of gamma_max / |c|^a")
      ->capture_default_str();
  cmd.add_option(p + "pn-theta-v", o.pn_theta_v, "Robust P^N: colour-consistency part")
      ->capture_default_str();
  cmd.add_option(p + "pn-truncation", o.pn_truncation, "Robust P^N: Q / |c| (<= 0.5)")
      ->capture_default_str();
  cmd.add_option(p + "sweeps", o.expansion.max_sweeps, "alpha-expansion sweeps at most")
      ->capture_default_str();
  cmd.add_option(p + "candidate-margin", o.expansion.candidate_margin,
                 "alpha-expansion label pruning: a pixel may take labels within this unary margin "
                 "of its best, or its neighbours' labels (inf = exact)")
      ->capture_default_str();
  cmd.add_option(p + "coarse-levels", o.coarse_levels,
                 "solve on 2x2 blocks first, this many levels coarser, and expand from there")
      ->capture_default_str();
}

std::string JoinCommandLine(int argc, char** argv) {
  std::string line;
  for (int i = 0; i < argc; ++i) {
    std::string a = i == 0 ? "semap" : argv[i];
    if (a.empty() || a.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                         "0123456789-_./=:,+@%") != std::string::npos) {
      std::string quoted = "'";
      for (const char c : a) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
      a = quoted + "'";
    }
    line += (i ? " " : "") + a;
  }
  return line;
}

void UseModelCrf(const CLI::App& cmd, const std::string& prefix, const SegmentationModel& model,
                 bool pn, ImageCrfOptions& crf, double& class_weighting) {
  const std::optional<ModelCrf>& fit = model.crf();
  if (!fit) return;
  const char* terms = fit->pn ? "Potts + P^N" : "Potts alone";
  if (fit->pn != pn) {
    LogWarning("the model's CRF parameters were fitted for " + std::string(terms) +
               "; this CRF takes the built-in ones");
    return;
  }
  const std::string p = "--" + prefix;
  std::string taken;
  const auto note = [&](const std::string& option, double value) {
    char text[32];
    std::snprintf(text, sizeof(text), " %g", value);
    taken += " " + p + option + text;
  };
  for (const FittedCrfParameter& parameter : kFittedCrfParameters) {
    if (cmd.count(p + parameter.option) > 0) continue;
    crf.*parameter.options_field = static_cast<float>((*fit).*parameter.model_field);
    note(parameter.option, (*fit).*parameter.model_field);
  }
  if (cmd.count(p + "class-weighting") == 0) {
    class_weighting = fit->class_weighting;
    note("class-weighting", fit->class_weighting);
  }
  if (!taken.empty()) {
    LogInfo("CRF parameters fitted for the model (" + std::string(terms) +
            (fit->fitted_on.empty() ? "" : ", " + fit->fitted_on) + "):" + taken);
  }
}

void UseModelCrf(const CLI::App& cmd, const std::string& prefix, const SegmentationModel& model,
                 LabelSequenceOptions& options) {
  if (options.crf == LabelSequenceOptions::Crf::kNone) return;
  UseModelCrf(cmd, prefix, model, options.crf == LabelSequenceOptions::Crf::kPn, options.image_crf,
              options.class_weighting);
}

void AddLabellingOptions(CLI::App& cmd, LabelSequenceOptions& o, const std::string& prefix) {
  const std::string p = "--" + prefix;
  AddChoice(cmd, p + "crf", o.crf, LabelSequenceOptions::kCrfNames,
            "CRF on the classifier's scores: none, pairwise Potts, or Potts + Robust P^N over "
            "mean-shift segments");
  cmd.add_option(p + "stride", o.stride,
                 "classify every N-th pixel and interpolate the probabilities (1 = every pixel)")
      ->capture_default_str();
  cmd.add_option(p + "test-scales", o.network.scales,
                 "network unary: average its probabilities over the image resized by each of "
                 "these, relative to the network's scale, each in [0.25, 2] (1 = one pass)")
      ->delimiter(',')
      ->allow_extra_args(false)
      ->capture_default_str();
  cmd.add_option(p + "camera-height", o.camera_height_m,
                 "camera above the road plane for the height cue, metres")
      ->capture_default_str();
  cmd.add_flag_function(
      p + "float-scores", [&o](std::int64_t) { o.scores_encoding = ScoresEncoding::kFloat32; },
      "write scores as float32 instead of uint8");
  cmd.add_option(
         p + "class-weighting", o.class_weighting,
         "class-weighted Potts from the model's training frequencies: boundaries of class c "
         "cost min(1, (K f_c)^x) (0 = plain Potts; --boundary-costs overrides)")
      ->capture_default_str();
  AddImageCrfOptions(cmd, o.image_crf, prefix);
}

void AddRecursiveOptions(CLI::App& cmd, RecursiveOptions& options, const std::string& prefix) {
  const std::string p = "--" + prefix;
  cmd.add_option(p + "region-size", options.superpixels.region_size_px,
                 "SLIC grid step at full resolution, pixels")
      ->capture_default_str();
  cmd.add_option(p + "slic-downsample", options.superpixels.downsample,
                 "SLIC clusters an image this many times smaller")
      ->capture_default_str();
  cmd.add_option(p + "slic-iterations", options.superpixels.iterations, "SLIC iterations")
      ->capture_default_str();
  cmd.add_option(p + "compactness", options.superpixels.compactness, "SLIC compactness m")
      ->capture_default_str();
  cmd.add_option(p + "feature-stride", options.features.stride,
                 "features sample every N-th pixel row and column")
      ->capture_default_str();
  cmd.add_option(p + "max-depth", options.features.max_depth_m,
                 "depth beyond this is missing, metres")
      ->capture_default_str();
  cmd.add_flag("!" + p + "single-frame", options.recursive,
               "infer every frame alone (no recursion over the previous frame)");
  cmd.add_option(p + "max-jump", options.max_jump_m,
                 "a larger motion between frames is an odometry failure, metres")
      ->capture_default_str();
  cmd.add_option(p + "max-jump-deg", options.max_jump_deg,
                 "a larger rotation between frames is an odometry failure, degrees")
      ->capture_default_str();
  cmd.add_option(p + "evidence-floor", options.evidence_floor,
                 "floor of the previous frame's marginals used as evidence")
      ->capture_default_str();
  cmd.add_option(p + "knn-approximation", options.knn_approximation,
                 "approximate k-NN: each neighbour's squared distance is within (1 + this) of the "
                 "exact one; 0 = exact")
      ->capture_default_str();
}

}  // namespace semap::app
