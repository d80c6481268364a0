#include "segmentation/label_sequence.h"

#include <cstdio>

namespace semap {

namespace {

std::filesystem::path FramePath(const std::filesystem::path& dir, const char* sub, int frame,
                                const char* extension) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d%s", frame, extension);
  return dir / sub / name;
}

}  // namespace

std::filesystem::path LabelIndexPath(const std::filesystem::path& labels_dir, int frame) {
  return FramePath(labels_dir, "index", frame, ".png");
}

std::filesystem::path LabelColorPath(const std::filesystem::path& labels_dir, int frame) {
  return FramePath(labels_dir, "color", frame, ".png");
}

std::filesystem::path ClassScoresPath(const std::filesystem::path& labels_dir, int frame) {
  return FramePath(labels_dir, "scores", frame, ".npz");
}

}  // namespace semap
