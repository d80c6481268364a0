#pragma once
// A stereo sequence on disk, opened lazily: Open() reads calibration, poses and file lists but
// no pixels; LoadFrame() reads one frame. Layouts (docs/file-formats.md):
//  - KITTI odometry: a sequence folder with calib.txt and image_0/image_1 (grayscale) or
//    image_2/image_3 (colour), optional times.txt, velodyne/, poses in <root>/poses/NN.txt,
//    <seq>/poses.txt or a single <seq>/poses*.txt; or a root with sequences/NN (one sequence);
//  - a Semap synthetic world (synth.json beside sequences/00, with ground truth folders);
//  - a manifest JSON ("format": "semap-dataset") listing images, intrinsics and baseline;
//  - an area JSON ("format": "semap-area"): several drives of one map area, whose poses share
//    one world frame, as one sequence of their frames one drive after the other (io/area.cc).

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/camera.h"
#include "core/frame.h"
#include "core/label_set.h"

namespace semap {

struct FramePaths {
  std::filesystem::path left;
  std::optional<std::filesystem::path> right;
  std::optional<std::filesystem::path> gt_labels;     ///< index PNG
  std::optional<std::filesystem::path> gt_depth;      ///< PFM, metres
  std::optional<std::filesystem::path> gt_instances;  ///< 16-bit PNG
  std::optional<std::filesystem::path> velodyne;      ///< KITTI .bin
};

/// One drive of a dataset: a plain dataset is one drive, an area several (their frames one drive
/// after the other).
struct DatasetDrive {
  std::filesystem::path root;  ///< the drive's dataset
  std::optional<std::filesystem::path> poses_path;
  int first = 0, end = 0;  ///< the drive's frames in the dataset's numbering, [first, end)
  int offset = 0;          ///< the drive's own number of frame `first` (a segment starts later)
};

/// True for a folder of images rather than a dataset: images directly in it and no KITTI
/// calib.txt, synth.json or sequences/ folder (e.g. CamVid's train/).
bool IsPlainImageFolder(const std::filesystem::path& path);

/// Immutable after Open(); LoadFrame is safe to call from several threads.
class Dataset {
 public:
  /// Detects the layout of `path` and opens it. Throws semap::Error naming the offending file
  /// (missing calibration, malformed lines, pose count different from the frame count, NaN
  /// poses, left/right size mismatch on the first frame, empty image folder...).
  static Dataset Open(const std::filesystem::path& path);
  /// Writes the area file `file` (docs/file-formats.md, "Area") of these drives, each on its own
  /// poses, atomically, and opens it: throws semap::Error as Open() does for drives that do not
  /// make an area (another camera, no poses), or naming `file` when it cannot be written.
  static Dataset WriteArea(const std::filesystem::path& file,
                           const std::vector<std::filesystem::path>& drives);

  /// "kitti", "synth", "manifest" or "area".
  const std::string& kind() const { return kind_; }
  const std::filesystem::path& root() const { return root_; }
  int size() const { return static_cast<int>(frames_.size()); }
  const StereoRig& rig() const { return rig_; }
  bool is_color() const { return color_; }
  cv::Size image_size() const { return {rig_.left.width, rig_.left.height}; }
  const std::vector<FramePaths>& frames() const { return frames_; }
  int num_right_images() const;
  const std::vector<double>& timestamps() const { return times_; }
  bool has_poses() const { return !poses_.empty(); }
  const std::vector<Pose>& poses() const {
    return poses_;
  }  ///< world_from_cam of the reference camera
  const std::optional<std::filesystem::path>& poses_path() const { return poses_path_; }
  /// Name of the label set of the ground-truth labels, when the dataset has them.
  const std::optional<std::string>& gt_label_set() const { return gt_label_set_; }
  bool has_gt_labels() const;
  bool has_gt_depth() const;
  /// Velodyne-to-reference-camera transform (KITTI "Tr"), when calibrated.
  const std::optional<Pose>& cam_from_velo() const { return cam_from_velo_; }
  /// The synthetic world's labelled mesh (synth datasets only).
  const std::optional<std::filesystem::path>& world_mesh() const { return world_mesh_; }

  /// Reads frame `index`. Throws semap::Error naming the file when an image is missing,
  /// truncated or of a size other than image_size().
  Frame LoadFrame(int index, const FrameParts& parts = {}) const;

  /// Replaces the dataset's poses with a KITTI poses file of all its frames (e.g. the odometry
  /// of the whole drive, for the segments of a workflow). Throws semap::Error naming `file` when
  /// it cannot be read or has another number of poses than the frames, or for an area (whose
  /// drives name their poses in the area file).
  void UsePoses(const std::filesystem::path& file);

  /// The drives whose frames this dataset holds, in order: one for a plain dataset, those of the
  /// area file for an area (a segment keeps the drives it overlaps, cut to its frames).
  std::vector<DatasetDrive> drives() const;
  /// Whether this is an area (several drives in one world frame).
  bool is_area() const { return !area_drives_.empty(); }
  /// The frames [first, end) of the drive that frame `index` belongs to: the range a sequence's
  /// neighbours and history may span (another drive's frames are elsewhere, at other times).
  std::pair<int, int> DriveRange(int index) const;

  /// A segment of a drive (docs/scale.md): frames [first, end) of this dataset, renumbered from
  /// 0, of which [core_first, core_end) (indices of this dataset) are the segment's own and the
  /// rest context, frames the per-frame stages need around it (the multi-view depth test, the
  /// recursive labeller's history) but whose results belong to the neighbouring segments.
  /// Throws semap::Error naming the dataset for a range outside it or a core outside the range.
  Dataset Segment(int first, int end, int core_first, int core_end) const;
  /// Of a segment: the index in the whole drive of its frame 0 (0 for a whole dataset).
  int frame_offset() const { return frame_offset_; }
  /// Of a segment: whether frame `index` (of the segment) is one of its own, not context.
  bool IsCore(int index) const { return index >= core_.first && index < core_.second; }
  /// Whether this is a segment with context frames or an offset (not a whole dataset).
  bool is_segment() const { return segment_; }
  /// The segment's own frames, [first, end) in its own numbering.
  std::pair<int, int> core() const { return core_; }

 private:
  static Dataset OpenKittiSequence(const std::filesystem::path& dir);
  static Dataset OpenManifest(const std::filesystem::path& file);
  static Dataset OpenArea(const std::filesystem::path& file);  // io/area.cc
  void AttachPoses(const std::filesystem::path& file);
  void CheckFirstFrame() const;
  /// Loads the label set the manifest `file` names; an unknown one is an error naming `file`.
  void LoadGtLabelSet(const std::filesystem::path& file);

  std::string kind_;
  std::filesystem::path root_;
  StereoRig rig_;
  bool color_ = false;
  std::vector<FramePaths> frames_;
  std::vector<double> times_;
  std::vector<Pose> poses_;
  std::optional<std::filesystem::path> poses_path_;
  std::optional<std::string> gt_label_set_;
  std::optional<LabelSet> gt_labels_;  ///< loaded once when the dataset has ground-truth labels
  std::optional<Pose> cam_from_velo_;
  std::optional<std::filesystem::path> world_mesh_;
  bool segment_ = false;
  int frame_offset_ = 0;
  std::pair<int, int> core_{0, INT32_MAX};
  std::vector<DatasetDrive> area_drives_;  ///< an area's drives; empty for a plain dataset
};

}  // namespace semap
