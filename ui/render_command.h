#pragma once
// `semap render` (the viewer's views rendered offscreen into PNGs) and bench/semap_bench_view.
// No VTK or Qt in this header; app/ includes it.

#include <filesystem>
#include <optional>
#include <string>

namespace semap::ui {

struct RenderRequest {
  std::filesystem::path project;  ///< project folder or dataset
  std::string view = "mesh";      ///< mesh | octree | map | image
  std::optional<int> frame;       ///< chase camera of this frame / image of this frame
  std::optional<std::filesystem::path> camera_file;  ///< ViewCamera JSON
  bool first_person = false;                         ///< --frame through the frame's own camera
  bool camera_path = false;  ///< flythrough: one PNG per step frames into `out`/
  int step = 1;
  int width = 1280, height = 720;
  std::string coloring = "label";  ///< mesh: label | rgb | height; octree: label | confidence
  int octree_level = 16;           ///< octree view: finest tree level drawn (16: leaves)
  bool show_free = false;          ///< octree view: free space too
  std::string mesh;                ///< mesh name (empty: chosen by ChooseMesh)
  std::string overlay = "labels";  ///< image view: none | labels | depth
  std::string source = "gt";       ///< image view: gt | pred
  double opacity = 0.5;
  bool side_by_side = false;
  std::filesystem::path out = "shot.png";

  /// Throws semap::Error for inconsistent options.
  void Check() const;
};

/// Renders and writes PNGs atomically; prints one line per file. Throws semap::Error for bad
/// input (missing layer, frame out of range, no X server).
void RunRender(const RenderRequest& request);

/// Opens `mesh_ply` (or, when empty, a generated grid surface of about `faces` faces) as the
/// viewer does and renders `frames` frames around it offscreen; prints the open time and the
/// render time per frame as JSON.
void RunBenchView(const std::filesystem::path& mesh_ply, int faces, int frames, int width,
                  int height);

}  // namespace semap::ui
