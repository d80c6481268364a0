#pragma once
// A project's report (`semap report`, the viewer's Charts dock): what every stage measured,
// read from the stages' records and outputs through the project layout, as sections of facts,
// charts and pictures. No stage runs again. Most charts are the stages' own figures; the report
// computes only what is cheap from their outputs: the drift by segment length from the poses,
// one frame's depth error map and a histogram over a few frames' depth, and the hand labels'
// agreement with the prediction.
//
// Everything here is data and files; the charts are drawn by ui/chart_renderer.h and the views
// of the 3D models by `semap render`'s code, both needing an X server.

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/label_set.h"
#include "core/progress.h"
#include "ui/workspace/scene_model.h"

namespace semap::ui::report {

/// One data series of a chart.
struct Series {
  enum class Style { kLine, kPoints, kBars };
  std::string name;  ///< the legend's entry
  std::vector<double> x, y;
  Rgb color{0, 0, 0};
  Style style = Style::kLine;
  float width = 2;  ///< line width or point size, pixels
  /// Bars: one colour per bar (e.g. the label set's class colours) instead of `color`.
  std::vector<Rgb> bar_colors;
};

struct Chart {
  enum class Kind {
    kXY,          ///< series of x and y
    kCategories,  ///< one bar per category and series, side by side; series' y per category
    kHeatMap,     ///< `cells`, categories x categories, row-major, in [0, 1]
  };
  std::string id;                       ///< file stem of its picture, unique in the report
  std::string title, x_label, y_label;  ///< axis titles say the unit
  Kind kind = Kind::kXY;
  std::vector<Series> series;
  std::vector<std::string> categories;
  std::vector<double> cells;
  bool equal_axes = false;  ///< kXY: a metre as long on both axes (a trajectory from above)
  /// kXY: the chart's point of each frame (a camera centre, a per-frame figure; NaN: none), for
  /// marking the viewer's current frame (MarkFrame). Empty: the chart does not follow frames.
  std::vector<double> frame_x, frame_y;
  std::string caption;
};

/// `chart` with frame `frame`'s point drawn over it as the series "this frame"; the chart as it
/// is when it does not follow frames or has no point for that frame.
Chart MarkFrame(const Chart& chart, int frame);

/// A view of the project rendered as `semap render` does (ui/render_command.h RenderRequest).
struct Shot {
  std::string file;           ///< PNG, relative to the report's folder
  std::string view = "mesh";  ///< mesh | octree | map | image
  std::string coloring = "label";
  std::string mesh;  ///< mesh name (empty: the default one)
  std::optional<int> frame;
  std::string overlay = "labels";  ///< image view: labels | depth
  std::string source = "gt";       ///< image view: gt | pred
  bool side_by_side = false;
  std::string caption;
};

/// A picture the report made itself (PNG, relative to the report's folder).
struct Picture {
  std::string file;
  std::string caption;
};

struct Section {
  std::string id, title;
  std::vector<std::pair<std::string, std::string>> facts;  ///< name, value with its unit
  std::vector<Chart> charts;
  std::vector<Shot> shots;
  std::vector<Picture> pictures;
  /// Classes with their colours, for the section's label pictures (empty: no legend).
  std::vector<Label> legend;
  std::string note;
};

struct Report {
  std::string title;
  std::vector<Section> sections;
  /// The section `id`, nullptr when the project has no such stage.
  const Section* Find(const std::string& id) const;
};

struct ReportOptions {
  int depth_frames = 10;  ///< frames sampled (evenly) for the histogram of depth error
  int label_frames = 3;   ///< frames shown with ground truth, prediction and error
  /// The frame of the depth maps and label strip shown first (nullopt: the middle one).
  std::optional<int> frame;
  /// Write the report's own pictures (the depth maps) and read frames for the depth histogram;
  /// false: the stages' figures alone, fast (the viewer's Charts dock).
  bool pictures = true;
};

/// Reads `model`'s project (SceneModel::Open of a project folder) and writes the pictures it
/// makes itself (depth and error maps) into `out_dir` (unused without options.pictures). Each
/// section appears only when the project has its stage; "run" always. A stage that skipped
/// itself, or whose outputs cannot be read, keeps its section with a note saying why (naming the
/// file). Throws semap::Error when `model` is not a project; semap::Cancelled on cancel.
Report BuildReport(const SceneModel& model, const std::filesystem::path& out_dir,
                   const ReportOptions& options, Progress& progress);

/// The PNG of chart `chart` in the report's folder.
std::string ChartFile(const Chart& chart);

/// Writes `out_dir`/index.html atomically: one self-contained page (no script, no remote
/// resource) of the sections, their facts as tables and their charts, shots and pictures as
/// relative PNG links, printable on A4.
void WriteReportHtml(const Report& report, const std::filesystem::path& out_dir);

/// The relative links of index.html's pictures, in page order (for checks).
std::vector<std::string> ReportLinks(const Report& report);

}  // namespace semap::ui::report
