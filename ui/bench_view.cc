// bench/semap_bench_view: opening a mesh or a whole project as the viewer does, phase by phase,
// and the offscreen render time per frame, full and through the level-of-detail proxy.
#include <QVTKOpenGLNativeWidget.h>
#include <unistd.h>

#include <QApplication>
#include <QSurfaceFormat>
#include <QWindow>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "io/ply.h"
#include "ui/main_window.h"
#include "ui/offscreen_window.h"
#include "ui/render_command.h"
#include "ui/scene_setup.h"
#include "ui/workspace/workspace.h"

namespace semap::ui {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

// Seconds since `since`, which moves to now: consecutive phases.
double Lap(Clock::time_point& since) {
  const Clock::time_point now = Clock::now();
  const double s = std::chrono::duration<double>(now - since).count();
  since = now;
  return s;
}

// A rolling surface of about `faces` triangles over 200 m x 200 m, banded into road, pavement
// and grass labels: a large mesh for timing only.
TriangleMesh GridSurface(int faces) {
  const int n = std::max(2, static_cast<int>(std::sqrt(faces / 2.0)));
  TriangleMesh mesh;
  const float step = 200.0f / n;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      const float x = i * step - 100, z = j * step;
      mesh.vertices.emplace_back(x, -0.5f * std::sin(x * 0.1f) * std::cos(z * 0.07f), z);
    }
  }
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      const uint8_t label = std::abs(i - n / 2) < n / 20 ? 0 : std::abs(i - n / 2) < n / 12 ? 3 : 8;
      mesh.faces.emplace_back(a, c, b);
      mesh.faces.emplace_back(b, c, d);
      mesh.face_labels.push_back(label);
      mesh.face_labels.push_back(label);
    }
  }
  return mesh;
}

// Milliseconds per frame of `frames` renders orbiting the current camera's focal point, so
// that every frame really redraws.
double OrbitMs(SceneRenderer& scene, OffscreenWindow& window, int frames) {
  const ViewCamera base = scene.GetCamera();
  Clock::time_point start = Clock::now();
  for (int i = 0; i < frames; ++i) {
    ViewCamera camera = base;
    const double angle = 2 * M_PI * (i + 1) / frames;
    const Vec3 offset = base.position - base.focal_point;
    camera.position = base.focal_point +
                      Vec3(offset.x() * std::cos(angle) - offset.z() * std::sin(angle), offset.y(),
                           offset.x() * std::sin(angle) + offset.z() * std::cos(angle));
    window.Render(camera);
  }
  return 1000 * Lap(start) / std::max(1, frames);
}

// Seconds since this process was launched (Linux: its start time in /proc), so that loading
// the Qt and VTK libraries counts.
double SecondsSinceLaunch() {
  std::ifstream stat("/proc/self/stat"), uptime("/proc/uptime");
  std::string field;
  std::getline(stat, field, ')');                 // "pid (name" may hold spaces
  for (int i = 0; i < 20 && stat >> field;) ++i;  // fields 3..22: the 22nd is the start time
  double up = 0;
  uptime >> up;
  const double ticks = static_cast<double>(sysconf(_SC_CLK_TCK));
  return up - std::stod(field) / ticks;
}

// Runs the event loop until `done` or `timeout_s`; false on timeout.
bool ProcessUntil(const std::function<bool()>& done, double timeout_s) {
  const Clock::time_point start = Clock::now();
  while (!done()) {
    if (std::chrono::duration<double>(Clock::now() - start).count() > timeout_s) return false;
    QApplication::processEvents(QEventLoop::AllEvents, 10);
  }
  return true;
}

// The viewer's start as RunViewer does it: first window, then the mesh loaded and drawn.
void BenchStartup(const fs::path& project) {
  nlohmann::json result;
  result["project"] = project.string();
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  int argc = 1;
  char name[] = "semap_bench_view";
  char* argv[] = {name, nullptr};
  result["main_s"] = SecondsSinceLaunch();
  QApplication app(argc, argv);
  result["qapplication_s"] = SecondsSinceLaunch();
  MainWindow window;
  result["main_window_s"] = SecondsSinceLaunch();
  // As RunViewer's ShowAndOpen(project), in its two steps: the window drawn, then the project
  // opened (its mesh loading in the background).
  window.ShowAndOpen("");
  result["first_window_s"] = SecondsSinceLaunch();
  if (!window.OpenPath(QString::fromStdString(project.string()))) {
    throw Error(project, "cannot be opened");
  }
  result["opened_s"] = SecondsSinceLaunch();
  if (!ProcessUntil([&] { return !window.Loading(); }, 60)) throw Error("the mesh never loaded");
  QApplication::processEvents();  // the mesh drawn
  result["mesh_shown_s"] = SecondsSinceLaunch();
  std::printf("%s\n", result.dump(2).c_str());
}

}  // namespace

void RunBenchView(const BenchViewRequest& request) {
  if (!request.startup.empty()) return BenchStartup(request.startup);
  nlohmann::json result;
  Clock::time_point lap = Clock::now();
  const Clock::time_point start = lap;
  SceneRenderer scene;
  std::shared_ptr<const TriangleMesh> mesh;
  Workspace workspace;
  if (!request.project.empty()) {
    // The viewer's own load sequence, timed by layer: the project, its mesh (read and
    // coloured), ground map and octree (read and cut into cubes), then the VTK scene.
    workspace.SetSynchronous(true);
    workspace.Open(request.project);
    if (workspace.mesh() == nullptr) throw Error(request.project, "has no mesh to open");
    mesh = workspace.mesh()->mesh;
    result["project"] = request.project.string();
    result["mesh"] = workspace.mesh()->name;
    result["workspace_open_s"] = Lap(lap);
    for (const auto& [layer, seconds] : workspace.load_seconds()) {
      result[layer + "_load_s"] = seconds;
    }
    result["octree_cells"] = workspace.voxels().centres.size();
    ShowWorkspace(workspace, scene);
    result["vtk_scene_s"] = Lap(lap);
  } else {
    // A mesh alone: read (or generated), coloured by label, into the scene.
    mesh = std::make_shared<const TriangleMesh>(request.mesh.empty() ? GridSurface(request.faces)
                                                                     : ReadPlyMesh(request.mesh));
    result["mesh"] = request.mesh.empty() ? "generated grid" : request.mesh.string();
    result["read_s"] = Lap(lap);
    const MeshColors colors =
        ColorMesh(*mesh, BestColoring(*mesh, MeshColoring::kLabel), LabelSet::Load("road13"));
    result["colors_s"] = Lap(lap);
    scene.SetMesh(*mesh, colors);
    result["vtk_arrays_s"] = Lap(lap);
  }
  scene.ResetCamera();
  OffscreenWindow window(scene, {request.width, request.height});
  window.Render();  // the first frame uploads everything to the GPU
  result["first_frame_s"] = Lap(lap);
  result["open_total_s"] = std::chrono::duration<double>(Clock::now() - start).count();
  result["faces"] = mesh->num_faces();
  result["vertices"] = mesh->num_vertices();
  result["face_confidence"] = !mesh->face_quality.empty();
  result["size"] = std::to_string(request.width) + "x" + std::to_string(request.height);
  result["frames"] = request.frames;
  result["render_ms_per_frame"] = OrbitMs(scene, window, request.frames);
  lap = Clock::now();
  scene.SetInteractive(true);
  result["proxy_build_s"] = Lap(lap);
  if (scene.proxy_faces() > 0 || scene.proxy_cubes() > 0) {
    result["proxy_faces"] = scene.proxy_faces();
    result["proxy_cubes"] = scene.proxy_cubes();
    window.Render();  // uploads the proxy
    result["proxy_first_frame_s"] = Lap(lap);
    result["interactive_ms_per_frame"] = OrbitMs(scene, window, request.frames);
  }
  if (workspace.is_open() && workspace.model().num_frames() > 1) {
    // Stepping the timeline as the viewer does: read the frame, compose the image view, move
    // the highlight and redraw the 3D view, through the proxy (the view draws the full scene
    // again once stepping pauses) and in full.
    const int steps = std::min(request.frames, workspace.model().num_frames() - 1);
    for (const bool interactive : {true, false}) {
      scene.SetInteractive(interactive);
      double read_s = 0, compose_s = 0;
      Clock::time_point step_start = Clock::now();
      for (int i = 1; i <= steps; ++i) {
        Clock::time_point part = Clock::now();
        workspace.SetFrame(i);
        read_s += Lap(part);
        const cv::Mat image = workspace.ComposedFrame();
        compose_s += Lap(part);
        scene.HighlightFrame(i);
        window.Render();
      }
      const double step_ms = 1000 * Lap(step_start) / steps;
      if (interactive) {
        // Playing draws through the proxies: the rate it can sustain, and where the time goes.
        result["frame_step_ms"] = step_ms;
        result["frame_read_ms"] = 1000 * read_s / steps;
        result["frame_compose_ms"] = 1000 * compose_s / steps;
        result["playback_max_fps"] = 1000 / step_ms;
      } else {
        result["frame_step_full_ms"] = step_ms;
      }
    }
  }
  std::printf("%s\n", result.dump(2).c_str());
}

}  // namespace semap::ui
