#pragma once
// Per-frame labellings of a dataset as the pipeline's "labels" stage writes them under
// PROJECT/labels: index/%06d.png (uint8 class index), color/%06d.png (palette colours) and
// scores/%06d.npz (per-pixel class probabilities, io/class_scores.h). Later stages (ground map,
// labelled mesh, octree) read them through these paths.

#include <filesystem>

namespace semap {

std::filesystem::path LabelIndexPath(const std::filesystem::path& labels_dir, int frame);
std::filesystem::path LabelColorPath(const std::filesystem::path& labels_dir, int frame);
std::filesystem::path ClassScoresPath(const std::filesystem::path& labels_dir, int frame);

}  // namespace semap
