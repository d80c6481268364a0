// The viewer's commands: `semap view` (desktop viewer), `semap render` (its views offscreen,
// for batch use) and `semap report` (a project's figures as a page of charts).

#include <cstdio>

#include "commands.h"
#include "core/error.h"
#include "io/project.h"
#include "terminal_progress.h"
#include "ui/render_command.h"
#include "ui/report_command.h"
#include "ui/viewer.h"

namespace semap::app {

namespace {

std::pair<int, int> ParseSize(const std::string& text) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X')) {
    throw Error("--size must be WIDTHxHEIGHT, e.g. 1280x720, got \"" + text + "\"");
  }
  return {w, h};
}

}  // namespace

void AddViewCommands(CLI::App& app, int argc, char** argv) {
  auto* view = app.add_subcommand(
      "view", "Desktop viewer of a project folder or dataset: mesh, trajectory, images, overlays");
  auto options = std::make_shared<ui::ViewerOptions>();
  view->add_option("PATH", options->path, "project folder or dataset (optional)");
  view->add_option("--frame", options->frame, "frame to show first");
  view->add_option("--tab", options->tab, "2D view shown first: image | overhead")
      ->check(CLI::IsMember({"image", "overhead"}));
  view->add_option("--screenshot", options->screenshot,
                   "save the window to this PNG once drawn and quit (docs, checks under Xvfb)");
  view->callback([options, argc, argv] {
    const int code = ui::RunViewer(argc, argv, *options);
    if (code != 0) throw Error("the viewer exited with code " + std::to_string(code));
  });

  auto* annotate = app.add_subcommand(
      "annotate",
      "Hand-label ground truth: opens the viewer in labelling mode on a project, a dataset or a "
      "plain image folder (brush, polygon, superpixel, flood, take-from tools, undo, autosave); "
      "with --script, runs an annotation script with no window (docs/annotation.md)");
  auto source = std::make_shared<std::string>();
  auto script = std::make_shared<std::string>();
  auto script_out = std::make_shared<std::string>();
  auto label = std::make_shared<ui::ViewerOptions>();
  label->labelling.on = true;
  annotate->add_option("SOURCE", *source, "project folder, dataset or folder of images")
      ->required();
  annotate->add_option("--labelset", label->labelling.labelset,
                       "label set (resources/labels); default: the dataset's ground truth's, or "
                       "the one the labels were made with; an image folder needs one");
  annotate
      ->add_option("--from", label->labelling.from,
                   "frames without labels start from: prediction | gt | empty")
      ->check(CLI::IsMember({"prediction", "gt", "empty"}))
      ->capture_default_str();
  annotate->add_option("--project", label->labelling.project,
                       "where the labels are kept (default: the project itself; for a dataset or "
                       "an image folder ./<name>-labels)");
  annotate
      ->add_option("--gt", label->labelling.ground_truth,
                   "image folder: its ground-truth label images (by stem)")
      ->check(CLI::ExistingDirectory);
  annotate
      ->add_option("--prediction", label->labelling.prediction,
                   "image folder: predicted label images or a `semap label` output folder")
      ->check(CLI::ExistingDirectory);
  annotate->add_option("--frame", label->frame, "frame to label first");
  annotate->add_flag("--3d", label->labelling.model,
                     "label the project's 3D model in the 3D view instead of its frames");
  annotate->add_option("--mesh", label->labelling.mesh,
                       "3D labelling: the mesh to label when the project has no hand-labelled "
                       "mesh yet: a PLY, or 'world' (a synthetic dataset's world mesh); default: "
                       "the project's labelled mesh, else its fused mesh");
  annotate
      ->add_option("--script", *script,
                   "run this annotation script with no window instead of opening one (its "
                   "\"mesh\" ops label the 3D model into PROJECT/annotations/mesh_labels.ply)")
      ->check(CLI::ExistingFile);
  annotate->add_option("--out", *script_out,
                       "with --script: write DIR/index, color, instances/<stem>.png instead of "
                       "keeping the labels in the project");
  annotate->add_option("--screenshot", label->screenshot,
                       "save the window to this PNG once drawn and quit");
  annotate->callback([label, source, script, script_out, argc, argv] {
    if (!script->empty()) {
      ui::RunAnnotationScriptCommand(*source, label->labelling, *script, *script_out);
      return;
    }
    if (!script_out->empty()) throw Error("--out goes with --script");
    label->path = *source;
    const int code = ui::RunViewer(argc, argv, *label);
    if (code != 0) throw Error("the viewer exited with code " + std::to_string(code));
  });

  auto* export_labels = app.add_subcommand(
      "export-labels",
      "Export a project's hand labels: OUT/index/<stem>.png (class ids), OUT/color/<stem>.png, "
      "OUT/instances/<stem>.png (16-bit) and OUT/frames.json (each frame's status)");
  auto export_project = std::make_shared<std::string>();
  auto export_out = std::make_shared<std::string>();
  export_labels->add_option("PROJECT", *export_project, "project (or labels folder of `annotate`)")
      ->required()
      ->check(CLI::ExistingDirectory);
  export_labels->add_option("--out", *export_out, "folder to write")->required();
  export_labels->callback(
      [export_project, export_out] { ui::RunExportLabels(*export_project, *export_out); });

  auto* render = app.add_subcommand(
      "render",
      "Render a view of a project offscreen into PNG (run under xvfb-run -a): one shot from a "
      "frame's camera or a camera file, or a flythrough along the trajectory");
  auto request = std::make_shared<ui::RenderRequest>();
  auto size = std::make_shared<std::string>("1280x720");
  auto frame = std::make_shared<int>(-1);
  auto camera = std::make_shared<std::string>();
  render->add_option("PROJECT", request->project, "project folder or dataset")->required();
  render->add_option("--view", request->view, "mesh | octree | map | image")->capture_default_str();
  render->add_option("--frame", *frame,
                     "frame N: mesh view from behind and above frame N's camera (its frustum "
                     "highlighted); map view centred on it; image view of frame N");
  render->add_option("--camera", *camera, "camera JSON file (docs/viewer.md)")
      ->check(CLI::ExistingFile);
  render->add_flag("--first-person", request->first_person,
                   "with --frame or --camera-path: through the frame's own camera");
  render->add_flag("--camera-path", request->camera_path,
                   "flythrough: one PNG per --step frames, OUT is a folder of %06d.png");
  render->add_option("--step", request->step, "frames between flythrough shots")
      ->capture_default_str();
  render->add_option("--size", *size, "WIDTHxHEIGHT")->capture_default_str();
  render
      ->add_option("--color", request->coloring,
                   "mesh: label | rgb | height | confidence; octree: label | confidence")
      ->capture_default_str();
  render
      ->add_option("--level", request->octree_level,
                   "octree view: finest tree level drawn, 1..16 (16: the leaves)")
      ->capture_default_str();
  render->add_flag("--free", request->show_free, "octree view: draw free space too");
  render
      ->add_option("--extent", request->map_extent_m,
                   "map view with --frame or --camera-path: metres shown top to bottom")
      ->capture_default_str();
  render->add_option("--mesh", request->mesh, "mesh to show: world or a stage name");
  render->add_option("--overlay", request->overlay, "image view: none | labels | depth")
      ->capture_default_str();
  render->add_option("--source", request->source, "image view overlay: gt | pred")
      ->capture_default_str();
  render->add_option("--opacity", request->opacity, "image view overlay opacity 0..1")
      ->capture_default_str();
  render->add_flag("--side-by-side", request->side_by_side,
                   "image view: ground truth above prediction");
  render->add_option("--out", request->out, "PNG to write (a folder with --camera-path)")
      ->required();
  render->callback([request, size, frame, camera] {
    std::tie(request->width, request->height) = ParseSize(*size);
    if (*frame >= 0) request->frame = *frame;
    if (!camera->empty()) request->camera_file = *camera;
    ui::RunRender(*request);
  });

  auto* report = app.add_subcommand(
      "report",
      "A project's report (run under xvfb-run -a): DIR/index.html, one page with each stage's "
      "figures as tables and charts (trajectory, drift, depth error, confusion, per-class "
      "scores, per-frame export) and views of its models, as PNGs beside it (docs/report.md)");
  auto report_request = std::make_shared<ui::ReportRequest>();
  auto report_size = std::make_shared<std::string>("960x540");
  auto report_frame = std::make_shared<int>(-1);
  auto report_out = std::make_shared<std::string>();
  report->add_option("PROJECT", report_request->project, "project folder")
      ->required()
      ->check(CLI::ExistingDirectory);
  report->add_option("--out", *report_out, "folder of the report (default: PROJECT/report)");
  report->add_option("--frame", *report_frame,
                     "frame of the depth maps and the first label strip (default: the middle)");
  report->add_option("--size", *report_size, "WIDTHxHEIGHT of the charts and views")
      ->capture_default_str();
  report->add_flag(
      "--no-views", [report_request](std::int64_t) { report_request->views = false; },
      "charts and tables only: no views of the models or the frames");
  report->callback([report_request, report_size, report_frame, report_out] {
    std::tie(report_request->width, report_request->height) = ParseSize(*report_size);
    if (*report_frame >= 0) report_request->frame = *report_frame;
    report_request->out = report_out->empty() ? ProjectLayout(report_request->project).ReportDir()
                                              : std::filesystem::path(*report_out);
    TerminalProgress progress;
    ui::RunReport(*report_request, progress);
  });
}

}  // namespace semap::app
