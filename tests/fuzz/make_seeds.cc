// Writes the seed corpora of the fuzz targets (tests/fuzz/corpus/<target>/), each a small valid
// file made by the engine's own writer, so that the fuzzers start from inputs the readers
// accept and mutate them from there. Run by `scripts/fuzz.sh --seeds`; the output is committed.
//
//   make_seeds OUT_DIR
#include <Eigen/Core>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <opencv2/core.hpp>
#include <random>
#include <string>

#include "core/label_set.h"
#include "core/progress.h"
#include "core/resources.h"
#include "edit/label_ops.h"
#include "io/atomic_file.h"
#include "io/class_scores.h"
#include "io/image_io.h"
#include "io/kitti.h"
#include "io/pfm.h"
#include "io/ply.h"
#include "io/project.h"
#include "octree/semantic_octree.h"
#include "recursive/knn_model.h"
#include "segmentation/segmentation_model.h"
#include "synth/sequence.h"
#include "ui/workspace/view_camera.h"

namespace semap {
namespace {
namespace fs = std::filesystem;

void Text(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  WriteTextFileAtomically(path, text);
}

// A road below a sky, in camvid11 ids (sky 0, road 3, void 11 on the bottom row).
TrainingImage ToyStreet(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 10);
  TrainingImage t{cv::Mat(24, 32, CV_8UC3), cv::Mat(24, 32, CV_8UC1), std::nullopt, "toy"};
  for (int y = 0; y < 24; ++y) {
    for (int x = 0; x < 32; ++x) {
      const bool sky = y < 10;
      const double grey = sky ? 210 : 110;
      for (int k = 0; k < 3; ++k) {
        t.image.at<cv::Vec3b>(y, x)[k] = cv::saturate_cast<std::uint8_t>(grey + noise(rng));
      }
      t.labels.at<std::uint8_t>(y, x) = y == 23 ? 11 : sky ? 0 : 3;
    }
  }
  return t;
}

void Write(const fs::path& out) {
  const LabelSet camvid = LabelSet::Load("camvid11");

  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0.5F}};
  mesh.faces = {{0, 1, 2}, {1, 3, 2}};
  mesh.face_labels = {3, 8};
  fs::create_directories(out / "ply");
  WritePly(out / "ply/mesh.ply", mesh);
  PointCloud cloud;
  cloud.points = {{0, 0, 1}, {2, 0, 3}};
  cloud.colors = {{{255, 0, 0}}, {{0, 255, 0}}};
  WritePly(out / "ply/cloud.ply", cloud);
  Text(out / "ply/ascii.ply",
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
       "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
       "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");

  fs::create_directories(out / "pfm");
  cv::Mat depth(3, 4, CV_32FC1, cv::Scalar(12.5F));
  depth.at<float>(1, 2) = std::numeric_limits<float>::infinity();  // no depth
  WritePfm(out / "pfm/depth.pfm", depth);

  // KITTI 00's calibration, rounded; a short drive; its times; a three-point scan.
  KittiCalib calib;
  Mat34 p = Mat34::Zero();
  p << 718.856, 0, 607.1928, 0, 0, 718.856, 185.2157, 0, 0, 0, 1, 0;
  calib.projections["P0"] = p;
  p(0, 3) = -386.1448;
  calib.projections["P1"] = p;
  fs::create_directories(out / "kitti_calib");
  WriteKittiCalib(out / "kitti_calib/calib.txt", calib);
  std::vector<Pose> poses(3, Pose::Identity());
  for (int i = 0; i < 3; ++i) poses[i].translation() = Eigen::Vector3d(0, 0, 0.8 * i);
  fs::create_directories(out / "kitti_poses");
  WriteKittiPoses(out / "kitti_poses/00.txt", poses);
  fs::create_directories(out / "kitti_times");
  WriteKittiTimes(out / "kitti_times/times.txt", {0.0, 0.103, 0.207});
  fs::create_directories(out / "velodyne");
  WriteVelodyneScan(out / "velodyne/000000.bin", {{5, 1, -1.7F, 0.3F}, {8, -2, -1.6F, 0.1F}});
  Text(out / "middlebury_calib/calib.txt",
       "cam0=[3979.911 0 1244.772; 0 3979.911 1019.507; 0 0 1]\n"
       "cam1=[3979.911 0 1369.115; 0 3979.911 1019.507; 0 0 1]\ndoffs=124.343\n"
       "baseline=193.001\nwidth=2964\nheight=1988\nndisp=270\nisint=0\nvmin=23\nvmax=245\n");

  ClassScores scores(4, 3, 2);
  for (int i = 0; i < 12; ++i) scores.p[2 * i] = 0.25F, scores.p[2 * i + 1] = 0.75F;
  fs::create_directories(out / "npy");
  fs::create_directories(out / "npz");
  WriteClassScores(out / "npy/scores.npy", scores);
  WriteClassScores(out / "npz/scores.npz", scores);

  fs::create_directories(out / "label_png");
  const TrainingImage street = ToyStreet(1);
  cv::Mat colours(street.labels.size(), CV_8UC3);
  for (int y = 0; y < colours.rows; ++y) {
    for (int x = 0; x < colours.cols; ++x) {
      const Rgb c = camvid.at(street.labels.at<std::uint8_t>(y, x)).color;
      colours.at<cv::Vec3b>(y, x) = {c[2], c[1], c[0]};
    }
  }
  WriteImage(out / "label_png/colours.png", colours);
  WriteImage(out / "label_png/ids.png", street.labels);

  Text(out / "label_set/labels.json", ReadFileBytes(ResourceDir() / "labels/object4.json"));

  {
    Project project = Project::OpenOrCreate(out / "project");
    project.SetDataset({{"path", "/data/street"}, {"frames", 3}});
    StageRecord depth_stage;
    depth_stage.key = "0123456789abcdef";
    depth_stage.summary = {{"frames", 3}};
    depth_stage.outputs = {"depth/000000.pfm"};
    project.RecordStage("depth", depth_stage);
    project.Save();
    fs::create_directories(out / "manifest");
    fs::rename(out / "project/manifest.json", out / "manifest/manifest.json");
    fs::remove_all(out / "project");
  }
  Text(out / "dataset_json/dataset.json",
       R"({"format": "semap-dataset", "version": 1, "label_set": "camvid11",
  "intrinsics": {"fx": 500, "cx": 15, "cy": 10}, "baseline_m": 0.3,
  "frames": [{"left": "l0.png", "right": "r0.png", "time": 1.5, "labels": "g0.png"}]})");
  Text(out / "synth_json/synth.json", SynthOptions{}.ToJson().dump(2));
  Text(out / "scene_edits/edits.json",
       R"({"format": "semap-scene-edits", "version": 1, "edits": [
  {"op": "move", "instance": 17, "translate": [1.5, 0, -3.0], "rotate_deg": 90},
  {"op": "delete", "instance": 22},
  {"op": "duplicate", "instance": 17, "translate": [0, 0, 6.0]},
  {"op": "insert", "model": "sedan", "color": [40, 60, 160], "position": [3.0, 0, 25.0], "yaw_deg": 0}]})");
  Text(out / "camera/camera.json", ui::ViewCameraToJson(ui::ViewCamera{}));
  Text(out / "edit_ops/ops.json",
       R"([{"op": "brush", "points": [[3, 4], [20, 30]], "radius": 5, "label": 3},
  {"op": "polygon", "points": [[1, 1], [40, 2], [30, 40]], "label": 8, "protect": "void"},
  {"op": "superpixel", "points": [[10, 10]], "label": 0, "scale": "fine"},
  {"op": "flood", "x": 50, "y": 40, "label": 4},
  {"op": "take", "points": [[5, 5], [60, 40]], "radius": 3, "source": "prediction"},
  {"op": "erase", "points": [[7, 7]], "radius": 2}, {"op": "undo"},
  {"op": "box-faces", "min": [0, 0, 0], "max": [1, 1, 1], "label": 3},
  {"op": "fill-faces", "face": 7, "label": 2}, {"op": "instances-faces", "label": 8}])");

  SegmentationOptions options;
  options.num_textons = 4;
  options.texton_images = 2;
  options.texton_samples = 400;
  options.pixels_per_image = 60;
  options.forest.num_trees = 1;
  options.forest.max_depth = 3;
  options.forest.tests_per_node = 10;
  const TrainingSet set{2, [](int i) { return ToyStreet(10 + i); }};
  fs::create_directories(out / "semapseg");
  SegmentationModel::Train(set, camvid, options, NullProgress()).Save(out / "semapseg/m.semapseg");
  SegmentationOptions network;  // the smallest network: width 4, one step
  network.kind = UnaryKind::kNetwork;
  network.network.width = 4;
  network.network.scale = 1;
  network.network.steps = 1;
  network.network.batch = 2;
  network.network.crop_width = network.network.crop_height = 16;
  SegmentationModel::Train(set, camvid, network, NullProgress()).Save(out / "semapseg/n.semapseg");

  RecursiveModel knn;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> uniform(0, 1);
  for (int i = 0; i < 8; ++i) {
    FeatureVector f;
    for (float& v : f) v = uniform(rng);
    knn.samples.push_back(f);
    knn.labels.push_back(static_cast<std::uint8_t>(i % 4));
  }
  knn.class_counts = {2, 2, 2, 2};
  fs::create_directories(out / "recursive_model");
  knn.Save(out / "recursive_model/m.srk");

  SemanticOctree octree(OctreeOptions{}, 4, "object4");
  const std::vector<Eigen::Vector3f> points = {{3, 0, 0}, {3, 0.2F, 0}, {3, 0, 0.2F}};
  const std::vector<std::uint8_t> labels = {0, 1, 2};
  octree.InsertLabelled(Eigen::Vector3d::Zero(), points, labels);
  fs::create_directories(out / "sot");
  octree.Write(out / "sot/tree.sot");
}

}  // namespace
}  // namespace semap

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_seeds OUT_DIR\n");
    return 2;
  }
  try {
    semap::Write(argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
