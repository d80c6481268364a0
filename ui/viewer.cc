#include "ui/viewer.h"

#include <QVTKOpenGLNativeWidget.h>

#include <QApplication>
#include <QSurfaceFormat>
#include <QTimer>
#include <cstdio>
#include <random>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/dataset.h"
#include "io/json_fields.h"
#include "io/project.h"
#include "semantic3d/semantic3d_sequence.h"
#include "ui/main_window.h"
#include "ui/workspace/annotation_script.h"
#include "ui/workspace/mesh_annotation.h"

namespace semap::ui {
namespace fs = std::filesystem;

int RunViewer(int argc, char** argv, const ViewerOptions& options) {
  // Must precede the QApplication so that every GL context VTK makes has this format.
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication app(argc, argv);
  QApplication::setApplicationName("semap viewer");
  MainWindow window;
  if (!window.ShowAndOpen(QString::fromStdString(options.path)) && !options.screenshot.empty()) {
    return 1;
  }
  if (options.labelling.on && !options.path.empty()) {
    try {
      const LabellingOptions& l = options.labelling;
      if (l.model) {
        if (!window.StartMeshLabelling(l.mesh, l.labelset)) return 1;
      } else if (!window.StartLabelling(MakeAnnotationSetup(
                     options.path, l.labelset, l.from, l.project, l.ground_truth, l.prediction))) {
        return 1;
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "semap: error: %s\n", e.what());
      return 1;
    }
  }
  if (options.frame >= 0) window.ShowFrame(options.frame);
  if (!options.tab.empty()) window.ShowTab(QString::fromStdString(options.tab));
  if (!options.screenshot.empty()) {
    // After the event loop has laid out and drawn the window once (the GL views need it) and
    // the layers read in the background have arrived.
    auto* poll = new QTimer(&window);
    QObject::connect(poll, &QTimer::timeout, &window, [&window, &options, poll] {
      if (window.Loading()) return;
      poll->stop();
      QTimer::singleShot(500, &window, [&window, &options] {
        const bool ok = window.SaveScreenshot(QString::fromStdString(options.screenshot));
        QApplication::exit(ok ? 0 : 1);
      });
    });
    poll->start(1000);
  }
  return QApplication::exec();
}

namespace {

// The "mesh" ops of a script, on the project's hand-labelled mesh.
void RunMeshAnnotationScript(const std::string& source, const LabellingOptions& labelling,
                             const nlohmann::json& script, const std::string& file) {
  if (!Project::Exists(source)) {
    throw Error(source, "is not a project: mesh labelling works on a project's mesh");
  }
  const Project project = Project::Open(source);
  if (!project.dataset().contains("path")) throw Error(project.manifest_path(), "names no dataset");
  const Dataset dataset = Dataset::Open(project.dataset()["path"].get<std::string>());
  const std::vector<Pose> poses = PoseSource{}.Resolve(&project, &dataset);
  const ProjectLayout layout(source);
  MeshAnnotationSetup setup{.project = source,
                            .labels = ResolveLabelSet(dataset, labelling.labelset),
                            .source = fs::exists(layout.AnnotationMesh())
                                          ? fs::path()
                                          : MeshToLabel(layout, &dataset, labelling.mesh),
                            .autosave_ms = 0};
  MeshAnnotationSession session(std::move(setup));
  const fs::path from = session.opened_from();
  const std::vector<MeshOp> ops = ParseMeshScript(script["mesh"], session, &dataset, file);
  const size_t changed = RunMeshScript(ops, session, &dataset, poses);
  std::printf("%zu mesh ops changed %zu faces of %s (of %zu), saved as %s\n", ops.size(), changed,
              from.c_str(), session.mesh().num_faces(), layout.AnnotationMesh().c_str());
}

}  // namespace

void RunAnnotationScriptCommand(const std::string& source, const LabellingOptions& labelling,
                                const std::string& script, const std::string& out) {
  const nlohmann::json j = json::ReadFile(script);
  // With --out the results go there and the labels kept for SOURCE stay as they are: the
  // session works in a scratch project.
  fs::path scratch;
  if (!out.empty()) {
    scratch =
        fs::temp_directory_path() / ("semap-annotate-" + std::to_string(std::random_device{}()));
  }
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ec;
      if (!dir.empty()) fs::remove_all(dir, ec);
    }
  } cleanup{scratch};
  if (j.is_object() && j.contains("mesh")) {
    if (!out.empty())
      throw Error("--out writes frames' labels; a mesh script saves into the project");
    RunMeshAnnotationScript(source, labelling, j, script);
    if (!j.contains("frames")) return;
  }
  AnnotationSetup setup =
      MakeAnnotationSetup(source, labelling.labelset, labelling.from,
                          scratch.empty() ? fs::path(labelling.project) : scratch,
                          labelling.ground_truth, labelling.prediction);
  setup.autosave_ms = 0;
  AnnotationSession session(std::move(setup));
  const std::vector<ScriptFrame> frames = ParseAnnotationScript(j, session, script);
  const int done = RunAnnotationScript(frames, session, out);
  std::printf("%d frames labelled by %s into %s\n", done, script.c_str(),
              out.empty() ? session.store().layout().AnnotationsDir().c_str() : out.c_str());
}

void RunExportLabels(const std::string& project, const std::string& out) {
  const AnnotationSetup setup = MakeAnnotationSetup(project, "", "empty", project);
  const AnnotationStore store(ProjectLayout(project), setup.labels);
  std::vector<std::string> stems;
  for (const AnnotatedFrame& frame : setup.frames) stems.push_back(frame.stem);
  const int written = store.Export(stems, out);
  std::printf("%d labelled frames of %zu exported to %s\n", written, stems.size(), out.c_str());
}

}  // namespace semap::ui
