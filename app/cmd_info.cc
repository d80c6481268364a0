#include <cstdio>
#include <string>

#include "commands.h"
#include "core/pose.h"
#include "io/dataset.h"

namespace semap::app {

void AddInfoCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("info",
                                 "Describe a dataset: frames, resolution, calibration, "
                                 "poses and ground truth (reads no pixels)");
  auto dataset_path = std::make_shared<std::string>();
  cmd->add_option("DATASET", *dataset_path,
                  "KITTI sequence folder, KITTI root with sequences/, synthetic world, or "
                  "dataset.json manifest")
      ->required();
  cmd->callback([dataset_path] {
    const Dataset d = Dataset::Open(*dataset_path);
    const StereoRig& rig = d.rig();
    std::printf("dataset     %s (%s)\n", d.root().string().c_str(), d.kind().c_str());
    std::printf("frames      %d\n", d.size());
    std::printf("resolution  %dx%d %s\n", rig.left.width, rig.left.height,
                d.is_color() ? "colour" : "grayscale");
    std::printf("intrinsics  fx %.3f  fy %.3f  cx %.3f  cy %.3f (pixels)\n", rig.left.fx,
                rig.left.fy, rig.left.cx, rig.left.cy);
    std::printf("baseline    %.4f m\n", rig.baseline_m);
    const int rights = d.num_right_images();
    if (rights == d.size()) {
      std::printf("right       all %d frames\n", rights);
    } else if (rights == 1 && d.frames()[0].right) {
      std::printf("right       frame 0 only\n");
    } else {
      std::printf("right       %d of %d frames\n", rights, d.size());
    }
    if (d.is_area()) {
      for (const DatasetDrive& drive : d.drives()) {
        const std::vector<Pose> poses(d.poses().begin() + drive.first,
                                      d.poses().begin() + drive.end);
        std::printf("drive       %s: frames %d:%d, poses %s, path length %.1f m, %.1f s\n",
                    drive.root.string().c_str(), drive.first, drive.end,
                    drive.poses_path ? drive.poses_path->string().c_str() : "?", PathLength(poses),
                    d.timestamps()[drive.end - 1] - d.timestamps()[drive.first]);
      }
    } else {
      if (d.has_poses()) {
        std::printf("poses       %zu from %s, path length %.1f m\n", d.poses().size(),
                    d.poses_path() ? d.poses_path()->string().c_str() : "?", PathLength(d.poses()));
      } else {
        std::printf("poses       none (odometry will estimate them)\n");
      }
      std::printf("duration    %.1f s\n", d.timestamps().back() - d.timestamps().front());
    }
    std::printf("velodyne    %s\n", d.frames()[0].velodyne ? "yes" : "no");
    std::printf("gt labels   %s\n", d.has_gt_labels() ? d.gt_label_set()->c_str() : "no");
    std::printf("gt depth    %s\n", d.has_gt_depth() ? "yes" : "no");
    if (d.world_mesh()) std::printf("world mesh  %s\n", d.world_mesh()->string().c_str());
  });
}

}  // namespace semap::app
