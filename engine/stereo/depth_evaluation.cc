#include "stereo/depth_evaluation.h"

#include "core/error.h"
#include "io/image_io.h"
#include "io/kitti.h"
#include "io/middlebury.h"
#include "io/pfm.h"
#include "stereo/point_cloud.h"

namespace semap {
namespace fs = std::filesystem;

DisparityMetrics EvaluateMiddlebury(const fs::path& scene_dir, StereoOptions options) {
  const MiddleburyCalib calib = ReadMiddleburyCalib(scene_dir / "calib.txt");
  const cv::Mat left = ReadImage(scene_dir / "im0.png", ImageMode::kColor);
  const cv::Mat right = ReadImage(scene_dir / "im1.png", ImageMode::kColor);
  const cv::Mat truth = ReadPfm(scene_dir / "disp0.pfm");
  if (left.size() != right.size() || left.size() != truth.size()) {
    throw Error(scene_dir, "im0.png, im1.png and disp0.pfm differ in size");
  }
  if (truth.type() != CV_32FC1) throw Error(scene_dir / "disp0.pfm", "expected one channel");
  if (calib.ndisp > options.num_disparities) options.num_disparities = (calib.ndisp + 15) / 16 * 16;
  options.Check();
  DisparityEvaluator evaluator;
  evaluator.Add(ComputeStereo(left, right, options).disparity, truth);
  return evaluator.Result();
}

nlohmann::json LidarDepthMetrics::ToJson() const {
  nlohmann::json b = nlohmann::json::array();
  for (const auto& band : bands) b.push_back(band.ToJson());
  return {{"frame", frame},
          {"lidar_pixels", lidar_pixels},
          {"density_pct", density_pct},
          {"median_rel_error_pct", median_rel_error_pct},
          {"p90_rel_error_pct", p90_rel_error_pct},
          {"bands", b}};
}

LidarDepthMetrics EvaluateAgainstLidar(const Dataset& dataset, int frame,
                                       const StereoOptions& options) {
  if (frame < 0 || frame >= dataset.size()) {
    throw Error(dataset.root(), "has no frame " + std::to_string(frame));
  }
  const FramePaths& paths = dataset.frames()[frame];
  if (!paths.right)
    throw Error(paths.left, "frame " + std::to_string(frame) + " has no right image");
  if (!paths.velodyne)
    throw Error(dataset.root(), "frame " + std::to_string(frame) + " has no velodyne scan");
  if (!dataset.cam_from_velo())
    throw Error(dataset.root(), "calib.txt has no Tr (velodyne to camera)");
  options.Check();
  const Frame f = dataset.LoadFrame(frame);
  const cv::Mat depth =
      DepthFromDisparity(ComputeStereo(f.left, f.right, options).disparity, dataset.rig(), options);
  // Tr maps velodyne points to cam0; the left camera may sit beside cam0 (colour KITTI).
  const Pose left_from_velo =
      dataset.rig().reference_from_left.inverse() * *dataset.cam_from_velo();
  cv::Mat lidar =
      DepthFromScan(ReadVelodyneScan(*paths.velodyne), left_from_velo, dataset.rig().left);
  lidar.setTo(0, lidar < options.min_depth_m);
  lidar.setTo(0, lidar > options.max_depth_m);
  std::vector<double> edges = {options.min_depth_m};
  for (double edge : {10.0, 20.0, 40.0}) {
    if (edge > edges.back() && edge < options.max_depth_m) edges.push_back(edge);
  }
  edges.push_back(options.max_depth_m);
  DepthEvaluator evaluator(edges, dataset.rig().baseline_m * dataset.rig().left.fx);
  evaluator.Add(depth, lidar);
  const DepthBandMetrics all = evaluator.Overall();
  LidarDepthMetrics m;
  m.frame = frame;
  m.lidar_pixels = all.pixels;
  m.density_pct = all.density_pct;
  m.median_rel_error_pct = all.median_rel_error_pct;
  m.p90_rel_error_pct = all.p90_rel_error_pct;
  m.bands = evaluator.Bands();
  return m;
}

}  // namespace semap
