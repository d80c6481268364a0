#pragma once
// `semap report PROJECT --out DIR`: the project's report as one HTML page with its charts and
// views as PNGs (ui/workspace/report.h). No VTK or Qt in this header; app/ includes it.

#include <filesystem>
#include <optional>

namespace semap {
class Progress;
}

namespace semap::ui {

struct ReportRequest {
  std::filesystem::path project;
  std::filesystem::path out;
  std::optional<int> frame;       ///< the frame of the depth and label pictures
  int width = 960, height = 540;  ///< of the charts and views, pixels
  bool views = true;              ///< render the 3D models and the frames' labels
};

/// Writes DIR/index.html and its PNGs; prints the page's path. Throws semap::Error for a
/// folder that is not a project or no X server; a stage whose outputs cannot be read, and a
/// chart or view that cannot be drawn, are left out with a note in their section.
void RunReport(const ReportRequest& request, Progress& progress);

}  // namespace semap::ui
