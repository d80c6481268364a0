#include "io/dataset.h"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <type_traits>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/image_io.h"
#include "io/json_fields.h"
#include "io/kitti.h"
#include "io/label_image.h"
#include "io/pfm.h"

namespace semap {
namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {

constexpr double kDefaultFrameRateHz = 10.0;

// name stem -> path for a folder that may be absent.
std::map<std::string, fs::path> ListByStem(const fs::path& dir, const std::string& extension) {
  std::map<std::string, fs::path> files;
  if (!fs::is_directory(dir)) return files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.is_regular_file() && entry.path().extension() == extension) {
      files[entry.path().stem().string()] = entry.path();
    }
  }
  return files;
}

// The value of `key` in the object `j` (whose keys `prefix` names, e.g. "intrinsics."), of
// JSON type string, integer or number as T is; `fallback` when missing. Throws semap::Error
// naming `file` and the key for a missing key without fallback or a value of another type.
template <class T>
T Field(const Json& j, const std::string& prefix, const std::string& key, const fs::path& file,
        std::optional<T> fallback = std::nullopt) {
  const std::string name = "\"" + prefix + key + "\"";
  if (!j.is_object())
    throw Error(file, name + ": " + (prefix.empty() ? "the file" : prefix) + " is not an object");
  const auto it = j.find(key);
  if (it == j.end()) {
    if (fallback) return *fallback;
    throw Error(file, name + " is missing");
  }
  const char* wanted = std::is_same_v<T, std::string> ? "a string"
                       : std::is_integral_v<T>        ? "an integer"
                                                      : "a number";
  const bool ok = std::is_same_v<T, std::string> ? it->is_string()
                  : std::is_integral_v<T>        ? it->is_number_integer()
                                                 : it->is_number();
  if (!ok) throw Error(file, name + " must be " + wanted + ", got " + it->dump());
  return it->get<T>();
}

std::optional<fs::path> FindPosesFile(const fs::path& sequence_dir) {
  const fs::path standard = sequence_dir.parent_path().parent_path() / "poses" /
                            (sequence_dir.filename().string() + ".txt");
  if (sequence_dir.parent_path().filename() == "sequences" && fs::exists(standard)) return standard;
  if (fs::exists(sequence_dir / "poses.txt")) return sequence_dir / "poses.txt";
  std::vector<fs::path> candidates;
  for (const auto& entry : fs::directory_iterator(sequence_dir)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && name.rfind("poses", 0) == 0 &&
        entry.path().extension() == ".txt") {
      candidates.push_back(entry.path());
    }
  }
  if (candidates.size() == 1) return candidates[0];
  return std::nullopt;
}

}  // namespace

Dataset Dataset::Open(const fs::path& path) {
  if (!fs::exists(path)) throw Error(path, "no such file or folder");
  if (fs::is_regular_file(path)) {
    if (path.extension() == ".json") {
      const Json j = json::ReadFile(path);
      if (json::Has(j, "format", "semap-synth")) return Open(path.parent_path());
      if (json::Has(j, "format", "semap-area")) return OpenArea(path);
      return OpenManifest(path);
    }
    throw Error(path, "not a dataset (expected a folder or a .json manifest)");
  }
  if (fs::exists(path / "synth.json")) {
    const fs::path manifest = path / "synth.json";
    const Json j = json::ReadFile(manifest);
    const auto text = [&](const char* key, std::optional<std::string> fallback) {
      return Field<std::string>(j, "", key, manifest, std::move(fallback));
    };
    Dataset d = OpenKittiSequence(path / text("sequence", "sequences/00"));
    d.kind_ = "synth";
    d.root_ = path;
    d.gt_label_set_ = text("label_set", "road13");
    if (j.contains("world_mesh")) d.world_mesh_ = path / text("world_mesh", std::nullopt);
    d.LoadGtLabelSet(manifest);
    return d;
  }
  if (fs::exists(path / "dataset.json")) return OpenManifest(path / "dataset.json");
  if (fs::exists(path / "calib.txt")) {
    // A sequence folder of a synthetic world keeps its ground truth.
    const fs::path world_root = path.parent_path().parent_path();
    if (path.parent_path().filename() == "sequences" && fs::exists(world_root / "synth.json")) {
      return Open(world_root);
    }
    return OpenKittiSequence(path);
  }
  if (fs::is_directory(path / "sequences")) {
    std::vector<fs::path> sequences;
    for (const auto& entry : fs::directory_iterator(path / "sequences")) {
      if (entry.is_directory()) sequences.push_back(entry.path());
    }
    std::sort(sequences.begin(), sequences.end());
    if (sequences.size() == 1) return OpenKittiSequence(sequences[0]);
    if (sequences.empty()) throw Error(path / "sequences", "empty folder: no KITTI sequences");
    throw Error(path, "holds " + std::to_string(sequences.size()) +
                          " sequences; open one of them, e.g. " + sequences[0].string());
  }
  throw Error(path,
              "not a dataset: expected calib.txt (KITTI sequence), sequences/ (KITTI root), "
              "synth.json or dataset.json");
}

Dataset Dataset::OpenKittiSequence(const fs::path& dir) {
  Dataset d;
  d.kind_ = "kitti";
  d.root_ = dir;
  const fs::path calib_path = dir / "calib.txt";
  const KittiCalib calib = ReadKittiCalib(calib_path);
  d.color_ = fs::is_directory(dir / "image_2");
  const std::string left_dir = d.color_ ? "image_2" : "image_0";
  const std::string right_dir = d.color_ ? "image_3" : "image_1";
  const std::string p_left = d.color_ ? "P2" : "P0";
  const std::string p_right = d.color_ ? "P3" : "P1";
  if (!fs::is_directory(dir / left_dir)) {
    throw Error(dir, "no image_0/ or image_2/ folder: not a KITTI odometry sequence");
  }
  for (const std::string& key : {p_left, p_right}) {
    if (calib.projections.count(key) == 0) {
      throw Error(calib_path, "missing " + key + " (needed for " + left_dir + "/)");
    }
  }
  const auto lefts = ListImageFiles(dir / left_dir);
  const auto rights = ListByStem(dir / right_dir, lefts[0].extension().string());
  const auto labels = ListByStem(dir / "gt_labels", ".png");
  const auto depths = ListByStem(dir / "gt_depth", ".pfm");
  const auto instances = ListByStem(dir / "gt_instances", ".png");
  const auto scans = ListByStem(dir / "velodyne", ".bin");
  for (const fs::path& left : lefts) {
    FramePaths f;
    f.left = left;
    const std::string stem = left.stem().string();
    auto find = [&stem](const std::map<std::string, fs::path>& m) -> std::optional<fs::path> {
      auto it = m.find(stem);
      if (it == m.end()) return std::nullopt;
      return it->second;
    };
    f.right = find(rights);
    f.gt_labels = find(labels);
    f.gt_depth = find(depths);
    f.gt_instances = find(instances);
    f.velodyne = find(scans);
    d.frames_.push_back(std::move(f));
  }
  const cv::Size size = ReadImageSize(lefts[0]);
  d.rig_ =
      StereoRig::FromKittiProjections(calib.projections.at(p_left), calib.projections.at(p_right),
                                      size.width, size.height, calib_path.string());
  if (calib.velo_to_cam) {
    if (!IsValidPose(*calib.velo_to_cam, 1e-2)) {
      throw Error(calib_path, "Tr is not a rigid transform");
    }
    d.cam_from_velo_ = PoseFromMatrix34(*calib.velo_to_cam);
  }
  if (fs::exists(dir / "times.txt")) {
    d.times_ = ReadKittiTimes(dir / "times.txt");
    if (d.times_.size() != d.frames_.size()) {
      throw Error(dir / "times.txt", "has " + std::to_string(d.times_.size()) +
                                         " timestamps but the sequence has " +
                                         std::to_string(d.frames_.size()) + " frames");
    }
  } else {
    for (int i = 0; i < d.size(); ++i) d.times_.push_back(i / kDefaultFrameRateHz);
  }
  if (auto poses = FindPosesFile(dir)) d.AttachPoses(*poses);
  d.CheckFirstFrame();
  return d;
}

Dataset Dataset::OpenManifest(const fs::path& file) {
  const Json j = json::ReadFile(file);
  const fs::path base = file.parent_path();
  Dataset d;
  d.kind_ = "manifest";
  d.root_ = file;
  try {
    if (Field<std::string>(j, "", "format", file) != "semap-dataset") {
      throw Error(file, "not a dataset manifest (format must be \"semap-dataset\")");
    }
    if (Field<int>(j, "", "version", file) != 1) throw Error(file, "unsupported manifest version");
    if (!j.contains("intrinsics")) throw Error(file, "\"intrinsics\" is missing");
    const Json& k = j["intrinsics"];
    d.rig_.left.fx = Field<double>(k, "intrinsics.", "fx", file);
    d.rig_.left.fy = Field<double>(k, "intrinsics.", "fy", file, d.rig_.left.fx);
    d.rig_.left.cx = Field<double>(k, "intrinsics.", "cx", file);
    d.rig_.left.cy = Field<double>(k, "intrinsics.", "cy", file);
    d.rig_.baseline_m = Field<double>(j, "", "baseline_m", file, 0.0);
    if (j.contains("label_set")) d.gt_label_set_ = Field<std::string>(j, "", "label_set", file);
    if (!j.contains("frames") || !j["frames"].is_array()) {
      throw Error(file, "\"frames\" must be a list of frames");
    }
    for (size_t i = 0; i < j["frames"].size(); ++i) {
      const Json& frame = j["frames"][i];
      const std::string at = "frames[" + std::to_string(i) + "].";
      const auto path_of = [&](const char* key) {
        return base / Field<std::string>(frame, at, key, file);
      };
      FramePaths f;
      f.left = path_of("left");
      if (frame.contains("right")) f.right = path_of("right");
      if (frame.contains("gt_labels")) f.gt_labels = path_of("gt_labels");
      if (frame.contains("gt_depth")) f.gt_depth = path_of("gt_depth");
      d.times_.push_back(Field<double>(
          frame, at, "time", file, static_cast<double>(d.frames_.size()) / kDefaultFrameRateHz));
      d.frames_.push_back(std::move(f));
    }
    if (d.frames_.empty()) throw Error(file, "manifest lists no frames");
    const cv::Size size = ReadImageSize(d.frames_[0].left);
    d.rig_.left.width = size.width;
    d.rig_.left.height = size.height;
    d.rig_.left.Check(file.string());
    if (d.num_right_images() > 0 && !(d.rig_.baseline_m > 0)) {
      throw Error(file, "right images are listed but baseline_m is missing or not positive");
    }
    d.color_ = ReadImage(d.frames_[0].left).channels() >= 3;
    if (j.contains("poses")) d.AttachPoses(base / Field<std::string>(j, "", "poses", file));
  } catch (const Json::exception& e) {
    throw Error(file, std::string("malformed manifest: ") + e.what());
  }
  d.LoadGtLabelSet(file);
  d.CheckFirstFrame();
  return d;
}

void Dataset::LoadGtLabelSet(const fs::path& file) {
  if (!gt_label_set_) return;
  if (!LabelSet::Exists(*gt_label_set_)) {
    throw Error(file, "\"label_set\": '" + *gt_label_set_ + "' is not one of Semap's label sets");
  }
  gt_labels_ = LabelSet::Load(*gt_label_set_);
}

void Dataset::AttachPoses(const fs::path& file) {
  std::vector<Pose> poses = ReadKittiPoses(file);
  if (poses.size() != frames_.size()) {
    throw Error(file, "has " + std::to_string(poses.size()) + " poses but the sequence has " +
                          std::to_string(frames_.size()) + " frames");
  }
  poses_ = std::move(poses);
  poses_path_ = file;
}

void Dataset::UsePoses(const fs::path& file) {
  if (is_area()) {
    throw Error(root_, "an area's poses are its drives': name them in the area file (\"poses\")");
  }
  AttachPoses(file);
}

std::vector<DatasetDrive> Dataset::drives() const {
  if (is_area()) return area_drives_;
  return {{root_, poses_path_, 0, size(), frame_offset_}};
}

std::pair<int, int> Dataset::DriveRange(int index) const {
  for (const DatasetDrive& drive : area_drives_) {
    if (index >= drive.first && index < drive.end) return {drive.first, drive.end};
  }
  return {0, size()};
}

Dataset Dataset::Segment(int first, int end, int core_first, int core_end) const {
  if (first < 0 || end > size() || first >= end) {
    throw Error(root_, "frames " + std::to_string(first) + ":" + std::to_string(end) +
                           " are not a range of its " + std::to_string(size()) + " frames");
  }
  if (core_first < first || core_end > end || core_first >= core_end) {
    throw Error(root_, "the segment's own frames " + std::to_string(core_first) + ":" +
                           std::to_string(core_end) + " are not inside its frames " +
                           std::to_string(first) + ":" + std::to_string(end));
  }
  Dataset d = *this;
  const auto slice = [first, end](auto& v) {
    if (v.empty()) return;
    v.assign(v.begin() + first, v.begin() + end);
  };
  slice(d.frames_);
  slice(d.times_);
  slice(d.poses_);
  d.area_drives_.clear();
  for (DatasetDrive drive : area_drives_) {  // those it overlaps, cut to [first, end)
    if (drive.end <= first || drive.first >= end) continue;
    drive.offset += std::max(0, first - drive.first);
    drive.first = std::max(drive.first, first) - first;
    drive.end = std::min(drive.end, end) - first;
    d.area_drives_.push_back(drive);
  }
  d.segment_ = true;
  d.frame_offset_ = frame_offset_ + first;
  d.core_ = {core_first - first, core_end - first};
  return d;
}

void Dataset::CheckFirstFrame() const {
  const FramePaths& f = frames_.front();
  if (f.right) {
    const cv::Size right = ReadImageSize(*f.right);
    if (right != image_size()) {
      throw Error(*f.right, "right image is " + std::to_string(right.width) + "x" +
                                std::to_string(right.height) + " but the left image is " +
                                std::to_string(image_size().width) + "x" +
                                std::to_string(image_size().height));
    }
  }
}

int Dataset::num_right_images() const {
  return static_cast<int>(std::count_if(frames_.begin(), frames_.end(),
                                        [](const FramePaths& f) { return f.right.has_value(); }));
}

bool Dataset::has_gt_labels() const {
  return gt_label_set_ && std::any_of(frames_.begin(), frames_.end(),
                                      [](const FramePaths& f) { return f.gt_labels.has_value(); });
}

bool Dataset::has_gt_depth() const {
  return std::any_of(frames_.begin(), frames_.end(),
                     [](const FramePaths& f) { return f.gt_depth.has_value(); });
}

Frame Dataset::LoadFrame(int index, const FrameParts& parts) const {
  SEMAP_CHECK(index >= 0 && index < size()) << "frame " << index << " of " << size();
  const FramePaths& paths = frames_[index];
  Frame frame;
  frame.index = index;
  frame.timestamp_s = times_[index];
  if (has_poses()) frame.world_from_cam = poses_[index];
  const ImageMode mode = color_ ? ImageMode::kColor : ImageMode::kGray;
  auto check_size = [this](const cv::Mat& m, const fs::path& p) {
    if (m.size() != image_size()) {
      throw Error(p, "image is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                         " but the sequence's images are " + std::to_string(image_size().width) +
                         "x" + std::to_string(image_size().height));
    }
  };
  if (parts.left) {
    frame.left = ReadImage(paths.left, mode);
    check_size(frame.left, paths.left);
  }
  if (parts.right && paths.right) {
    frame.right = ReadImage(*paths.right, mode);
    check_size(frame.right, *paths.right);
  }
  if (parts.ground_truth) {
    if (paths.gt_labels && gt_labels_) {
      frame.gt_labels = ReadLabelIndexImage(*paths.gt_labels, *gt_labels_);
      check_size(frame.gt_labels, *paths.gt_labels);
    }
    if (paths.gt_depth) {
      frame.gt_depth = ReadPfm(*paths.gt_depth);
      if (frame.gt_depth.type() != CV_32FC1)
        throw Error(*paths.gt_depth, "depth must be one channel");
      check_size(frame.gt_depth, *paths.gt_depth);
    }
    if (paths.gt_instances) {
      frame.gt_instances = ReadImage(*paths.gt_instances);
      if (frame.gt_instances.type() != CV_16UC1) {
        throw Error(*paths.gt_instances, "instance images must be 16-bit single-channel");
      }
      check_size(frame.gt_instances, *paths.gt_instances);
    }
  }
  return frame;
}

bool IsPlainImageFolder(const fs::path& path) {
  if (!fs::is_directory(path) || fs::exists(path / "calib.txt") ||
      fs::exists(path / "synth.json") || fs::exists(path / "sequences")) {
    return false;
  }
  for (const auto& entry : fs::directory_iterator(path)) {
    if (IsImageFile(entry.path())) return true;
  }
  return false;
}

}  // namespace semap
