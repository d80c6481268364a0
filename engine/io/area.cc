// An area (docs/file-formats.md, "Area"): several drives of one map area, their poses in one
// world frame (GNSS, or each drive's odometry aligned to the map), as one dataset of their frames,
// one drive after the other. The stages that accumulate a model (fusion, octree, ground map,
// labelled mesh) then map every drive into the same tiles; the per-frame stages keep to each
// drive (Dataset::DriveRange).

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/checksum.h"
#include "core/error.h"
#include "io/atomic_file.h"
#include "io/dataset.h"
#include "io/json_fields.h"

namespace semap {
namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {

bool SameCamera(const PinholeCamera& a, const PinholeCamera& b) {
  const auto close = [](double x, double y) {
    return std::abs(x - y) <= 1e-9 * std::abs(x) + 1e-12;
  };
  return a.width == b.width && a.height == b.height && close(a.fx, b.fx) && close(a.fy, b.fy) &&
         close(a.cx, b.cx) && close(a.cy, b.cy);
}

std::string DescribeRig(const StereoRig& rig) {
  const PinholeCamera& c = rig.left;
  char text[160];
  std::snprintf(text, sizeof(text), "%dx%d, fx %.3f fy %.3f cx %.3f cy %.3f, baseline %.4f m",
                c.width, c.height, c.fx, c.fy, c.cx, c.cy, rig.baseline_m);
  return text;
}

// Two drives of one synthetic world have byte-identical world meshes.
std::uint64_t FileHash(const fs::path& file) { return Fnv1a(ReadFileBytes(file)); }

}  // namespace

Dataset Dataset::OpenArea(const fs::path& file) {
  const Json j = json::ReadFile(file);
  if (!json::Has(j, "version", 1)) throw Error(file, "unsupported area version (expected 1)");
  if (!j.contains("drives") || !j["drives"].is_array() || j["drives"].empty()) {
    throw Error(file,
                "\"drives\" must be a non-empty list of {\"dataset\": PATH[, \"poses\": FILE]}");
  }
  const fs::path base = file.parent_path();
  const auto resolve = [&base](const std::string& p) {
    const fs::path path(p);
    return path.is_absolute() ? path : base / path;
  };
  Dataset area;
  area.kind_ = "area";
  area.root_ = file;
  std::optional<std::uint64_t> world_hash;
  bool same_world = true;
  for (size_t i = 0; i < j["drives"].size(); ++i) {
    const Json& entry = j["drives"][i];
    const std::string where = file.string() + ": drives[" + std::to_string(i) + "]";
    if (!entry.is_object() || !entry.contains("dataset")) {
      throw Error(where + ": expected {\"dataset\": PATH[, \"poses\": FILE]}");
    }
    const fs::path root = resolve(json::StringOr(entry, "dataset", "", where));
    for (const DatasetDrive& earlier : area.area_drives_) {
      if (fs::weakly_canonical(earlier.root) == fs::weakly_canonical(root)) {
        throw Error(where + ": " + root.string() +
                    " is listed twice (a drive's frames are mapped once)");
      }
    }
    Dataset drive = Open(root);
    if (drive.is_area()) throw Error(where + ": " + root.string() + " is an area, not a drive");
    const std::string poses = json::StringOr(entry, "poses", "", where);
    if (!poses.empty()) drive.UsePoses(resolve(poses));
    if (!drive.has_poses()) {
      throw Error(where + ": " + root.string() +
                  " has no poses; an area's drives need poses in its world frame (\"poses\")");
    }
    if (i == 0) {
      area.rig_ = drive.rig_;
      area.color_ = drive.color_;
      area.gt_label_set_ = drive.gt_label_set_;
      area.gt_labels_ = drive.gt_labels_;
      area.cam_from_velo_ = drive.cam_from_velo_;
    } else {
      if (!SameCamera(drive.rig_.left, area.rig_.left) ||
          std::abs(drive.rig_.baseline_m - area.rig_.baseline_m) > 1e-9) {
        throw Error(where + ": " + root.string() + " has another camera (" +
                    DescribeRig(drive.rig_) + ") than the area's first drive (" +
                    DescribeRig(area.rig_) + ")");
      }
      if (drive.color_ != area.color_) {
        throw Error(where + ": " + root.string() + " has " + (drive.color_ ? "colour" : "grey") +
                    " images, the area's first drive " + (area.color_ ? "colour" : "grey"));
      }
      if (drive.gt_label_set_ != area.gt_label_set_) {
        throw Error(where + ": " + root.string() +
                    "'s ground-truth labels are in another label "
                    "set than the first drive's");
      }
      const bool same_velo = drive.cam_from_velo_.has_value() == area.cam_from_velo_.has_value() &&
                             (!drive.cam_from_velo_ || drive.cam_from_velo_->matrix().isApprox(
                                                           area.cam_from_velo_->matrix(), 1e-9));
      if (!same_velo) area.cam_from_velo_.reset();
    }
    // The world mesh (synthetic drives) scores the area only when every drive shares it.
    if (!drive.world_mesh_) {
      same_world = false;
    } else if (same_world) {
      const std::uint64_t hash = FileHash(*drive.world_mesh_);
      if (world_hash && *world_hash != hash) same_world = false;
      if (!area.world_mesh_) area.world_mesh_ = drive.world_mesh_;
      world_hash = hash;
    }
    DatasetDrive d{root, drive.poses_path_, area.size(), area.size() + drive.size(), 0};
    area.frames_.insert(area.frames_.end(), drive.frames_.begin(), drive.frames_.end());
    area.times_.insert(area.times_.end(), drive.times_.begin(), drive.times_.end());
    area.poses_.insert(area.poses_.end(), drive.poses_.begin(), drive.poses_.end());
    area.area_drives_.push_back(d);
  }
  if (!same_world) area.world_mesh_.reset();
  return area;
}

Dataset Dataset::WriteArea(const fs::path& file, const std::vector<fs::path>& drives) {
  Json j = {{"format", "semap-area"}, {"version", 1}, {"drives", Json::array()}};
  for (const fs::path& drive : drives) {
    j["drives"].push_back({{"dataset", fs::absolute(drive).lexically_normal().string()}});
  }
  WriteTextFileAtomically(file, j.dump(2) + "\n");
  return Open(file);
}

}  // namespace semap
