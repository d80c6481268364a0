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
  std::string coloring = "label";  ///< mesh: label | rgb | height | confidence; octree: label |
                                   ///< confidence
  int octree_level = 16;           ///< octree view: finest tree level drawn (16: leaves)
  bool show_free = false;          ///< octree view: free space too
  std::string mesh;                ///< mesh name (empty: chosen by ChooseMesh)
  std::string overlay = "labels";  ///< image view: none | labels | depth
  std::string source = "gt";       ///< image view: gt | pred
  double opacity = 0.5;
  bool side_by_side = false;
  double map_extent_m = 60;  ///< map view with --frame: metres shown top to bottom
  std::filesystem::path out = "shot.png";

  /// Throws semap::Error for inconsistent options.
  void Check() const;
};

/// Renders and writes PNGs atomically; prints one line per file. Throws semap::Error for bad
/// input (missing layer, frame out of range, no X server).
void RunRender(const RenderRequest& request);

struct BenchViewRequest {
  std::filesystem::path project;  ///< a project opened as the viewer does, or
  std::filesystem::path mesh;     ///< a mesh PLY, or (both empty) a generated grid surface
  int faces = 1'000'000;          ///< of about this many faces
  int frames = 50;
  int width = 1280, height = 720;
  /// Instead: the viewer's start on this project, as `semap view PROJECT` (a QApplication and
  /// the main window): seconds from the process's launch to the first window on screen and to
  /// the mesh drawn in it.
  std::filesystem::path startup;
};

/// Opens the request's project or mesh as the viewer does and renders `frames` frames around it
/// offscreen, full and through the level-of-detail proxy; prints the time of every opening
/// phase and the render times per frame as JSON. Throws semap::Error like RunRender.
void RunBenchView(const BenchViewRequest& request);

}  // namespace semap::ui
